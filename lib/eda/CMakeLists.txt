add_library(saferoute_eda STATIC filters.cpp cda.cpp highpass.cpp recording.cpp)
target_link_libraries(saferoute_eda PUBLIC saferoute_io saferoute_signal PRIVATE saferoute_warnings)
