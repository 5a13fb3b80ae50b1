add_library(saferoute_formats STATIC xdf.cpp)
target_include_directories(saferoute_formats PRIVATE ${XDF_INCLUDE_DIR})
target_link_libraries(saferoute_formats PUBLIC saferoute_io PRIVATE saferoute_warnings ${XDF_LIBRARY})
