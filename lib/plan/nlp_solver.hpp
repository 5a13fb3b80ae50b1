// What the strategy (plan/solver.hpp) asks of a nonlinear-programming solver: one run on a
// formulation from a point, with the barrier's start, the screening and an iteration
// limit; an Attempt back. Ipopt is the one there is (plan/ipopt_solver.hpp); a second
// solver is added beside it by implementing this interface.
#pragma once

#include <Eigen/Dense>
#include <optional>

#include "plan/formulation.hpp"
#include "plan/solve_types.hpp"

namespace saferoute::plan {

// Stop a start once it is feasible and clearly worse than the best cost found so far
// (SolveTuning::screening_*); without an incumbent, never.
struct Screening {
  std::optional<double> incumbent;  // the best cost (s) of an earlier start
  int iterations = 0;
  double ratio = 0.0, infeasibility = 0.0;
  int infeasible_iterations = 0;
};

// Where a run starts, for an interior-point method's barrier: from a guess; from a
// feasible, nearly optimal point alone (a replan from the rest of the last plan, a polish
// of the initial guess); or from such a point with its multipliers (a re-solve after
// refinement).
enum class BarrierStart { guess, point, point_and_multipliers };

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  // One run from x0 (the formulation's variables). `duals`: the multipliers to start from
  // (with BarrierStart::point_and_multipliers). The attempt's trajectory is the run's last
  // point, its termination what the solver reports and whether that point meets the rows.
  virtual Attempt run(const Formulation& f, const Eigen::VectorXd& x0, int start,
                      BarrierStart barrier, const Screening& screening, const Duals* duals,
                      int max_iterations) = 0;
};

}  // namespace saferoute::plan
