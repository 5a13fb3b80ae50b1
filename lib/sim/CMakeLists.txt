add_library(saferoute_sim STATIC flight_path.cpp parameters.cpp physiology.cpp
                                 participant.cpp study.cpp truth.cpp)
target_link_libraries(saferoute_sim PUBLIC saferoute_io saferoute_random saferoute_features saferoute_experiment saferoute_model
                      PRIVATE saferoute_warnings)
