add_library(saferoute_io STATIC error.cpp file.cpp log.cpp csv.cpp json.cpp ranges.cpp)
target_include_directories(saferoute_io PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(saferoute_io PUBLIC nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB ${LIBDEFLATE_LIBRARY} saferoute_warnings)
