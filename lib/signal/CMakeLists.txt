add_library(saferoute_signal STATIC statistics.cpp bateman.cpp resample.cpp local_polynomial.cpp)
target_include_directories(saferoute_signal PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(saferoute_signal PUBLIC Eigen3::Eigen PRIVATE saferoute_warnings)
