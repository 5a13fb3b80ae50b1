# Each tool is a thin main.cpp over the library (docs/architecture.md).
function(saferoute_tool name)
  add_executable(${name} ${name}/main.cpp)
  target_link_libraries(${name} PRIVATE saferoute_cli ${ARGN} saferoute_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

saferoute_tool(vr-simulate saferoute_sim)
saferoute_tool(feature-extract saferoute_experiment)
saferoute_tool(hmm-fit saferoute_model)
saferoute_tool(arousal-eval saferoute_model)
saferoute_tool(subject-split saferoute_model)
saferoute_tool(path-plan saferoute_plan)
saferoute_tool(eda-preprocess saferoute_eda)
