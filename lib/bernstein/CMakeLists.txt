add_library(saferoute_bernstein STATIC bernstein.cpp)
target_include_directories(saferoute_bernstein PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(saferoute_bernstein PUBLIC Eigen3::Eigen PRIVATE saferoute_warnings)
