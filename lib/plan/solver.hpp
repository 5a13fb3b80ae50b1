// The strategy of a solve: the initial guesses and the corridor's ways as starts, the
// working set of clearance rows, the continuation in the degree, the refinement of the
// discretisation until the cost that is minimised is the cost that is reported, and the
// deadline. It drives an NLP solver through plan/nlp_solver.hpp (Ipopt 3.11, interior
// point with the exact Hessian and the condensed KKT factorisation: plan/ipopt_solver.hpp).
// Options in, a Summary out (plan/solve_types.hpp).
#pragma once

#include <vector>

#include "model/model.hpp"
#include "plan/problem.hpp"
#include "plan/solve_types.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

// The initial guesses: the problem's own (if any) first, then a smooth curve from start to
// goal, then curves bowed to alternating sides by growing amounts. Each has the boundary
// velocities and meets the speed and acceleration limits on its control points.
std::vector<Trajectory> initial_guesses(const Problem& problem, int count,
                                        const SolveOptions& options = {});

// Solves from the initial guesses, keeps the best, refines the discretisation until the
// reported penalty is the dense rule's (and the arousal cap holds between nodes).
Summary solve(const Problem& problem, const model::ArousalModel* model,
              const SolveOptions& options);

}  // namespace saferoute::plan
