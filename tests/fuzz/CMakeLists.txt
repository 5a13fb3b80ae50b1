# libFuzzer targets (make fuzz): built with clang, -fsanitize=fuzzer plus the sanitizers the
# whole build uses (SAFEROUTE_SANITIZE). Each links the one library module it exercises.
foreach(target csv json study model problem path)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_csv PRIVATE saferoute_io)
target_link_libraries(fuzz_json PRIVATE saferoute_io)
target_link_libraries(fuzz_study PRIVATE saferoute_experiment)
target_link_libraries(fuzz_model PRIVATE saferoute_model)
target_link_libraries(fuzz_problem PRIVATE saferoute_plan)
target_link_libraries(fuzz_path PRIVATE saferoute_plan)
