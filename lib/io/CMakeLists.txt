configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/io/version.hpp @ONLY)
# The commit, at every build (a file that changes only with the commit).
set(commit_source ${PROJECT_BINARY_DIR}/generated/io/commit.cpp)
add_custom_target(saferoute_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${commit_source}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${commit_source}
  COMMENT "" VERBATIM)
add_library(saferoute_io STATIC error.cpp file.cpp output.cpp log.cpp csv.cpp json.cpp ranges.cpp time_axis.cpp
                                ${commit_source})
add_dependencies(saferoute_io saferoute_commit)
target_include_directories(saferoute_io PUBLIC ${PROJECT_SOURCE_DIR}/lib
                                               ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(saferoute_io PUBLIC nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB ${LIBDEFLATE_LIBRARY} saferoute_warnings)
