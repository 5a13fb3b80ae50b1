# Ipopt is used by solver.cpp and ipopt_linear_solver.cpp only; everything else is
# solver-independent.
add_library(saferoute_plan STATIC problem.cpp track.cpp arousal.cpp trajectory.cpp formulation.cpp score.cpp ranking.cpp scenes.cpp corridor.cpp follow.cpp
                                  solver.cpp verify.cpp output.cpp quadrature.cpp refinement.cpp
                                  kkt.cpp dense_ldlt.cpp nnls.cpp ipopt_linear_solver.cpp)
target_link_libraries(saferoute_plan PUBLIC saferoute_bernstein saferoute_model saferoute_io saferoute_random
                      Eigen3::Eigen PRIVATE PkgConfig::IPOPT saferoute_warnings)
