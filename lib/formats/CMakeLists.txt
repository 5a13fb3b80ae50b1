# read_xdf opens the plugin, which alone links libxdf (see the top-level CMakeLists.txt).
add_library(saferoute_xdf_plugin MODULE xdf_plugin.cpp)
set_target_properties(saferoute_xdf_plugin PROPERTIES OUTPUT_NAME saferoute-xdf PREFIX ""
                      LIBRARY_OUTPUT_DIRECTORY ${SAFEROUTE_PLUGIN_BUILD_DIR})
target_include_directories(saferoute_xdf_plugin PRIVATE ${PROJECT_SOURCE_DIR}/lib ${XDF_INCLUDE_DIR})
target_link_libraries(saferoute_xdf_plugin PRIVATE saferoute_warnings ${XDF_LIBRARY})
install(TARGETS saferoute_xdf_plugin LIBRARY DESTINATION ${SAFEROUTE_PLUGIN_INSTALL_DIR})

add_library(saferoute_formats STATIC edf.cpp isolated.cpp xdf.cpp xdf_chunks.cpp)
target_compile_definitions(
  saferoute_formats PRIVATE SAFEROUTE_PLUGIN_RELATIVE_DIR="${SAFEROUTE_PLUGIN_RELATIVE_DIR}"
                            SAFEROUTE_PLUGIN_BUILD_DIR="${SAFEROUTE_PLUGIN_BUILD_DIR}")
target_link_libraries(saferoute_formats PUBLIC saferoute_io PRIVATE saferoute_warnings
                                                                    ${CMAKE_DL_LIBS})
add_dependencies(saferoute_formats saferoute_xdf_plugin)
