add_library(saferoute_random STATIC random.cpp)
target_include_directories(saferoute_random PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(saferoute_random PRIVATE saferoute_warnings)
