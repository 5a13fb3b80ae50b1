add_library(saferoute_eda STATIC filters.cpp cda.cpp)
target_link_libraries(saferoute_eda PUBLIC saferoute_io saferoute_signal PRIVATE saferoute_warnings)
