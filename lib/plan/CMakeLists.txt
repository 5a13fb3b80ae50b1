# Three layers. saferoute_plan_nlp: the problem as a nonlinear program (variables, cost,
# constraint blocks, their derivatives), its verification and refinement, without any
# solver. saferoute_plan_ipopt: Ipopt behind plan/nlp_solver.hpp, with the condensed KKT
# factorisation; the only target that links Ipopt. saferoute_plan: the strategy of a solve
# (starts, corridor, working set, continuation, refinement, deadline) and what is built on
# it (replanning, ranking, scoring, output).
add_library(saferoute_plan_nlp STATIC problem.cpp track.cpp arousal.cpp trajectory.cpp
                                      formulation.cpp blocks/node_chain_rule.cpp
                                      blocks/boundary_velocity.cpp blocks/derivative_hull.cpp
                                      blocks/clearance.cpp blocks/arousal_nodes.cpp quadrature.cpp
                                      verify.cpp refinement.cpp nnls.cpp solve_types.cpp)
target_link_libraries(saferoute_plan_nlp PUBLIC saferoute_bernstein saferoute_model saferoute_io
                      Eigen3::Eigen PRIVATE saferoute_warnings)

add_library(saferoute_plan_ipopt STATIC ipopt_solver.cpp ipopt_linear_solver.cpp kkt.cpp
                                        dense_ldlt.cpp)
target_link_libraries(saferoute_plan_ipopt PUBLIC saferoute_plan_nlp
                      PRIVATE PkgConfig::IPOPT saferoute_warnings)

add_library(saferoute_plan STATIC solver.cpp corridor.cpp scenes.cpp follow.cpp ranking.cpp
                                  score.cpp output.cpp)
target_link_libraries(saferoute_plan PUBLIC saferoute_plan_nlp saferoute_plan_ipopt
                      saferoute_random PRIVATE saferoute_warnings)
