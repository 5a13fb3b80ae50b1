add_library(saferoute_experiment STATIC study.cpp recordings.cpp extract.cpp session.cpp)
target_link_libraries(saferoute_experiment PUBLIC saferoute_io saferoute_signal saferoute_features
                      PRIVATE saferoute_formats saferoute_warnings)
