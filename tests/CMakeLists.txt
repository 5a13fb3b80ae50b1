include(Catch)

# Unit tests: one executable per library module.
function(saferoute_unit_test name)
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} Catch2::Catch2WithMain saferoute_warnings)
  catch_discover_tests(${name} TEST_PREFIX "${name} ")
endfunction()

saferoute_unit_test(test_csv saferoute_io)
saferoute_unit_test(test_file_json saferoute_io)
saferoute_unit_test(test_cli saferoute_cli)
saferoute_unit_test(test_formats saferoute_formats)
saferoute_unit_test(test_signal saferoute_signal)
saferoute_unit_test(test_features saferoute_features)
saferoute_unit_test(test_sim saferoute_sim)
saferoute_unit_test(test_experiment saferoute_experiment)
saferoute_unit_test(test_model saferoute_model)
saferoute_unit_test(test_bernstein saferoute_bernstein saferoute_random)
saferoute_unit_test(test_plan saferoute_plan saferoute_random)
saferoute_unit_test(test_score saferoute_plan)
saferoute_unit_test(test_ranking saferoute_plan)
saferoute_unit_test(test_corridor saferoute_plan)
saferoute_unit_test(test_solver saferoute_plan)
target_compile_definitions(test_corridor PRIVATE SAFEROUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
saferoute_unit_test(test_kkt saferoute_plan saferoute_random)
saferoute_unit_test(test_eda saferoute_eda saferoute_sim saferoute_random)
target_compile_definitions(test_eda PRIVATE SAFEROUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_plan PRIVATE SAFEROUTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End-to-end tests: the real binaries on real files (tests/cli/*.sh). Sanitized binaries
# run 5 to 10 times slower (make sanitize), and the machine may be busy.
set(cli_timeout 300)
if(SAFEROUTE_SANITIZE)
  set(cli_timeout 1500)
endif()
file(GLOB cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(script ${cli_tests})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME "cli: ${name}" COMMAND bash ${script})
  set_tests_properties("cli: ${name}" PROPERTIES
    ENVIRONMENT "BIN=${PROJECT_BINARY_DIR}/bin;SRC=${PROJECT_SOURCE_DIR}"
    TIMEOUT ${cli_timeout})
endforeach()
# In CI, test_install runs make install in a clean copy: a portable build of its own.
set_tests_properties("cli: test_install" PROPERTIES TIMEOUT 1800)

# Layers: the library names no flag and no exit status (tests/style/check_lib_names_no_flag.py).
add_test(NAME "style: library without flags" COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/style/check_lib_names_no_flag.py)
set_tests_properties("style: library without flags" PROPERTIES ENVIRONMENT "SRC=${PROJECT_SOURCE_DIR}")

# The documentation's figures are measured ones (tests/style/check_doc_numbers.py).
add_test(NAME "style: documented figures" COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/style/check_doc_numbers.py)
set_tests_properties("style: documented figures" PROPERTIES ENVIRONMENT "SRC=${PROJECT_SOURCE_DIR}")

# Style: the sources follow .clang-format.
add_test(NAME "style: clang-format" COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/style/check_format.sh)
set_tests_properties("style: clang-format" PROPERTIES ENVIRONMENT "SRC=${PROJECT_SOURCE_DIR}"
                     SKIP_RETURN_CODE 77)
