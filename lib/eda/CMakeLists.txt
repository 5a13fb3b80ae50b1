add_library(saferoute_eda STATIC filters.cpp cda.cpp ledalab.cpp scr.cpp plot.cpp process.cpp compare.cpp cvx.cpp events.cpp highpass.cpp recording.cpp units.cpp plausibility.cpp text_export.cpp artefacts.cpp fixed_lag.cpp live.cpp)
target_link_libraries(saferoute_eda PUBLIC saferoute_io saferoute_signal PRIVATE saferoute_model saferoute_formats Eigen3::Eigen saferoute_warnings ${CMAKE_DL_LIBS})
target_compile_definitions(saferoute_eda PRIVATE SAFEROUTE_BIOSIG_SONAME="${BIOSIG_SONAME}")
