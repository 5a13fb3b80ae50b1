// The constraint blocks of the planning NLP (plan/formulation.hpp lists them and their
// rows), one file each. Every block writes its values, Jacobian and Hessian in the
// physical unknowns (control points, t_f, excess variables); the formulation maps them to
// its scaled variables and keeps the working set. Internal to lib/plan.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plan/arousal.hpp"
#include "plan/formulation.hpp"
#include "plan/problem.hpp"

namespace saferoute::plan::blocks {

// N (P_1 - P_0) = v_0 t_f and N (P_N - P_{N-1}) = v_f t_f, per axis (m).
std::unique_ptr<ConstraintBlock> make_boundary_velocity(const Problem& p);

// The control points of the order-th derivative curve (1: velocity, 2: acceleration),
// after subdivision at `breaks`, within `limit` in norm: by the convex-hull property the
// whole derivative curve is.
std::unique_ptr<ConstraintBlock> make_derivative_hull(const std::string& name, const Problem& p,
                                                      int order, double limit,
                                                      const std::vector<double>& breaks,
                                                      double reference_time, double margin);

// The Bernstein coefficients of the squared distance to a keep-out zone, on each piece
// between `breaks`, at least its radius squared.
std::unique_ptr<ConstraintBlock> make_clearance(const KeepOut& k, const Problem& p, double margin,
                                                const std::vector<double>& breaks);

// f_beta(x(s_j)) - e_j <= bound at the nodes s_j for one human: the penalty's excess rows
// (bound b_a, the excess variables from `first_excess` on) or the arousal cap (bound A,
// first_excess -1: none).
std::unique_ptr<ConstraintBlock> make_arousal_nodes(const std::string& name, const Human& human,
                                                    const Problem& p, const ArousalField& field,
                                                    const std::vector<double>& nodes, double bound,
                                                    double margin, int first_excess = -1);

}  // namespace saferoute::plan::blocks
