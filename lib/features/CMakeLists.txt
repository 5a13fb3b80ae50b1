add_library(saferoute_features INTERFACE)
target_include_directories(saferoute_features INTERFACE ${PROJECT_SOURCE_DIR}/lib)
