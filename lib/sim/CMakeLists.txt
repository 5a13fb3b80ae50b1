add_library(saferoute_sim STATIC random.cpp flight_path.cpp parameters.cpp physiology.cpp
                                 participant.cpp study.cpp)
target_link_libraries(saferoute_sim PUBLIC saferoute_io saferoute_features saferoute_experiment
                      PRIVATE saferoute_warnings)
