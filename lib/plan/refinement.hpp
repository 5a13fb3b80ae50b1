// What the solver checks after a solve, and how it refines the discretisation until the
// result is honest and tight: the penalty by the optimiser's rule against a dense rule, the
// arousal cap between nodes, the speed and acceleration hulls against the curve, and the
// working set of clearance rows.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "plan/formulation.hpp"
#include "plan/solve_types.hpp"

namespace saferoute::plan {

// Whether x meets every imposed constraint (feasible) or every row, imposed or not
// (feasible_everywhere), to `tolerance` in the formulation's scaled units.
bool feasible(const Formulation& f, const Eigen::VectorXd& x, double tolerance);
bool feasible_everywhere(const Formulation& f, const Eigen::VectorXd& x, double tolerance);
// The largest violation of any row, imposed or not (scaled units; 0 when feasible).
double violation(const Formulation& f, const Eigen::VectorXd& x);

// Whether x is a first-order stationary (KKT) point of f: the gradient of Ipopt's objective
// (J / T) is a combination of the gradients of the imposed rows and the bounds within
// `active` of their bounds (scaled units), with the signs the bounds ask for, to `tolerance`
// (max norm, relative to the gradient's). Then `duals` gets those multipliers. A refined
// discretisation whose optimum is the last solution needs no solve (rest to rest at N = 5:
// the speed pieces split twice, the second time to the same optimum).
bool stationary(const Formulation& f, const Eigen::VectorXd& x, double active, double tolerance,
                Duals& duals);

// The clearance rows to impose: those already imposed and those within
// SolveTuning::clearance_window of their bound at any of the points.
std::map<std::string, std::vector<char>> near_rows(const Formulation& f,
                                                   const std::vector<Eigen::VectorXd>& points,
                                                   const SolveOptions& options);

// The figures of one pass: penalty by both rules, the largest arousal peak (with a cap),
// the hull gaps.
Refinement measure(const Formulation& f, const Attempt& attempt, const SolveOptions& options);
bool penalty_agrees(const Problem& problem, const Refinement& pass, const SolveOptions& options);
bool hulls_tight(const Refinement& pass);
// The next discretisation: panels that end at the integrand's kinks, cap nodes at the
// arousal peaks above the cap, loose derivative pieces halved.
Discretisation refined(const Formulation& f, const Attempt& attempt, const Refinement& pass,
                       const SolveOptions& options);

// Error(data) when the cap is below the predicted arousal at the start or the goal.
void check_cap_at_endpoints(const Formulation& f);

}  // namespace saferoute::plan
