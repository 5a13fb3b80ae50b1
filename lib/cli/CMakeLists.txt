add_library(saferoute_cli STATIC tool.cpp)
target_link_libraries(saferoute_cli PUBLIC saferoute_io CLI11::CLI11 PRIVATE saferoute_warnings)
