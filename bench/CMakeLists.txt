# Library kernels under Google Benchmark (Debian libbenchmark-dev); `make bench` runs them
# with the whole-tool timings of scripts/bench.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: bench/ is not built")
  return()
endif()
add_executable(saferoute_bench kernels.cpp)
target_link_libraries(saferoute_bench PRIVATE saferoute_sim saferoute_experiment saferoute_model benchmark::benchmark
                      saferoute_warnings)
set_target_properties(saferoute_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_executable(saferoute_plan_bench plan.cpp)
target_link_libraries(saferoute_plan_bench PRIVATE saferoute_plan saferoute_warnings)
set_target_properties(saferoute_plan_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
add_executable(saferoute_eda_bench eda.cpp)
target_link_libraries(saferoute_eda_bench PRIVATE saferoute_eda saferoute_sim saferoute_warnings)
set_target_properties(saferoute_eda_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
