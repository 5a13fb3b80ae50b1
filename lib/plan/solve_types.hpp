// What a solve is asked and what it reports, shared by the strategy (plan/solver.hpp) and
// the NLP solvers it drives (plan/nlp_solver.hpp): the options, an attempt's result, the
// refinement's figures and the summary.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plan/formulation.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

enum class Derivatives {
  exact,               // the formulation's own derivatives (the default)
  finite_differences,  // forward differences, as BeBOT's SLSQP does: for comparison only
                       // (always with the limited-memory Hessian)
};

enum class Hessian {
  exact,           // the Lagrangian's exact second derivatives (the default)
  limited_memory,  // Ipopt's L-BFGS approximation, for comparison
};

enum class LinearSolver {
  condensed,  // the planner's own KKT factorisation (plan/kkt.hpp): the default
  mumps,      // Ipopt's MUMPS, for comparison
};

// The planner's constants, each with the reason for its value. A user has no reason to
// change them; the tests and benchmarks vary some to compare.
struct SolveTuning {
  // A solve that the exact Hessian has not brought to convergence in this many iterations
  // is done again with the limited-memory Hessian (every problem of the tests that the
  // exact Hessian solves, it mostly solves in under 200; those it stalls on rarely converge).
  int exact_hessian_patience = 200;
  // Ipopt's tol and constr_viol_tol: well below the constraint margin, so a converged
  // point meets every limit.
  double tolerance = 1e-8;
  // Every inequality's margin (scaled units): larger than Ipopt's bound relaxation and
  // violation tolerance (1e-8), so that the exact verification never finds a limit
  // exceeded; small enough to cost nothing measurable (t_f changes by ~1e-7 relative).
  double constraint_margin = 1e-7;
  // A converged point is accepted when every scaled constraint holds to this: a point
  // beyond it is a solver failure, not rounding.
  double feasibility_tolerance = 1e-6;
  // A refined discretisation is not solved when the last solution, which meets its rows,
  // is already stationary on it: the rows and bounds within `active_tolerance` of their
  // bounds (scaled; 10 times the margin) balance the cost's gradient to
  // `stationarity_tolerance` (relative, max norm; 100 times Ipopt's tol, well above the
  // residual where a split keeps the optimum and well below it where the solution moves).
  double active_tolerance = 1e-6;
  double stationarity_tolerance = 1e-6;
  // Initial guesses: smooth curves (cubic Hermite with the boundary velocities, plus a
  // bump to the side); each bowed guess swings out by this fraction of the chord more than
  // the last (0.25: the detours of an intersection's corners). Its duration is the least
  // that meets the speed and acceleration limits on its derivative curves' control points,
  // times this factor (slightly above 1: every limit strictly met at the start).
  double bow_fraction = 0.25;
  double guess_time_factor = 1.02;
  // A later start is abandoned once, after `screening_iterations` iterations, it is
  // nearly feasible (scaled violation below `screening_infeasibility`) with a cost above
  // `screening_ratio` times the best found: a nearly feasible interior-point iterate's
  // objective rarely falls by a quarter.
  int screening_iterations = 10;
  double screening_ratio = 1.25;
  double screening_infeasibility = 1.0;
  // A later start infeasible (above screening_infeasibility) for this many iterations in
  // a row is abandoned too: a straight line through obstacles can run to the iteration cap
  // after the other starts have converged.
  int screening_infeasible_iterations = 20;
  // The penalty the optimiser sees and the dense rule's must agree to this (relative, or
  // absolute in the penalty's units) or the quadrature is refined and the problem solved
  // again from the last solution.
  double penalty_agreement = 0.01;
  double penalty_agreement_absolute = 1e-9;
  // A refinement pass's re-solve is capped at the iterations of the solve it refines, and
  // at least this many: the last solution meets every refined row, so a pass that has not
  // converged by then ends the refinement with that solution.
  int least_pass_iterations = 50;
  // The velocity and acceleration curves are split into at most this many pieces.
  int max_derivative_pieces = 32;
  // The working set: a clearance row is imposed when within this scaled distance of its
  // bound (squared-distance coefficient below (1 + window) r^2) at a start or a solution;
  // a solve is repeated until its solution leaves every other row further than that.
  // (Speed and acceleration rows are always imposed: a working set there cost more
  // re-solves than it saved.)
  double clearance_window = 3.0;
};

// Where a solve starts when its caller has a solution of its own: path-follow's replans
// and the continuation in the degree.
struct StartContext {
  // What the problem's own initial guess is, in the messages about it.
  std::string initial_guess_name = "the feasible initial guess";
  // The problem's own initial guess is nearly optimal (a replan from the rest of the last
  // plan): solved with the warm barrier (small mu and push), not Ipopt's cold start.
  bool warm_initial_guess = false;
  // The pieces of the first formulation (a replan's: its plan's on the rest of the flight,
  // where the rest of that plan meets every row); empty lists: the problem's equal pieces.
  PieceBreaks breaks;
};

// What a user of the planner sets (path-plan's and path-follow's options), the tuning and
// the start.
struct SolveOptions {
  int starts = 3;             // initial guesses: the straight line, then detours to alternate sides
  int max_iterations = 1000;  // Ipopt iterations per start and per re-solve
  Derivatives derivatives = Derivatives::exact;
  Hessian hessian = Hessian::exact;
  LinearSolver linear_solver = LinearSolver::condensed;
  bool verbose = false;  // Ipopt's iteration log and each start's result on stderr
  // Re-solves of the refinement at most (a refined quadrature, cap or derivative pieces).
  int max_refinements = 8;
  // Tight, not only safe: a bounded control point of the split velocity or acceleration
  // curve that is at its limit may exceed the curve (at its Greville abscissa) by at most
  // this fraction of the limit; the pieces where it does are halved and the problem solved
  // again. A gap of 0.5% leaves t_f within about 0.5% of the optimum (time scaling).
  double hull_tolerance = 0.005;
  // Continuation in the degree: a problem with a penalty or cap (and no initial guess of
  // its own) of at least twice this degree is solved first at this degree from every
  // start, then at its own from that optimum as its initial guess (elevated: the same
  // curve, so never worse), with every start only if that fails. The exact Hessian through
  // the arousal model is most indefinite far from an optimum (docs/performance.md). 0: off.
  int continuation_degree = 10;
  // A wall-clock deadline (a replanner's time budget): an Ipopt run still going then stops
  // at its next iteration (Termination::time_limit), and so does every later one.
  std::optional<std::chrono::steady_clock::time_point> deadline;

  SolveTuning tuning;
  StartContext start;

  // Whether every setting is within its range; if not, `error` (when given) says which
  // and why. solve() refuses invalid options.
  bool validate(std::string* error = nullptr) const;
};

// The deadline `seconds` after `from`, as SolveOptions::deadline takes it.
inline std::chrono::steady_clock::time_point time_after(std::chrono::steady_clock::time_point from,
                                                        double seconds) {
  return from + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(seconds));
}

enum class Termination {
  converged,             // Ipopt converged to a point that meets every constraint
  converged_acceptable,  // Ipopt's acceptable level, every constraint met
  kept_initial_guess,    // no start did better than the feasible initial guess: it is returned
  infeasible,            // Ipopt reports local infeasibility, or its point breaks a constraint
  iteration_limit,       // max_iterations reached
  abandoned,             // stopped by screening: clearly worse than an earlier start
  time_limit,            // stopped at SolveOptions::deadline
  failed,                // any other Ipopt failure (restoration, numerical trouble)
  no_corridor,           // the keep-outs close every way from start to goal (no solve)
};
const char* termination_name(Termination t);

struct Attempt {
  int start = 0;  // -1: the initial guess itself; refinements keep the start they refine
  Termination termination = Termination::failed;
  std::string message;  // what happened, in words (includes Ipopt's status)
  int iterations = 0;
  double solve_time_s = 0.0;
  double evaluation_time_s = 0.0;  // of it, in the formulation's cost and constraints
  Cost cost;
  Trajectory trajectory;
  Duals duals;     // the solution's multipliers (empty for the initial guess itself)
  int degree = 0;  // of the curve solved for (lower than the problem's in a continuation)
  bool usable() const;
};

// One pass of the refinement: the rule in force, the penalty by it and by the dense rule.
struct Refinement {
  int panels = 1, nodes = 0, cap_nodes = 0, speed_pieces = 1, acceleration_pieces = 1;
  double quadrature_penalty = 0.0;  // gamma * the integral by the optimiser's rule
  double dense_penalty = 0.0;       // gamma * the integral by adaptive Gauss-Kronrod
  double max_arousal = 0.0;         // the largest local maximum of f_beta (with a cap)
  // The largest hull gap (see hull_gaps) of each derivative limit, 0 where it is absent,
  // and whether a piece with a gap above hull_tolerance can still be split.
  double speed_hull_gap = 0.0, acceleration_hull_gap = 0.0;
  bool hulls_refinable = false;
  int iterations = 0;  // of the solve that produced this pass's path; 0: none, the last
                       // path was already stationary on it
  int imposed_rows = 0, all_rows = 0;  // constraint rows in the working set, and in all
};

struct Summary {
  Termination termination = Termination::failed;
  std::string message;
  Attempt best;                   // the usable attempt of least cost, else the last one
  std::vector<Attempt> attempts;  // every start, then every re-solve of the refinement
  std::vector<Refinement> refinements;
  bool penalty_agrees = true;  // the last pass's penalties agree (and the cap holds)
  bool hulls_tight = true;     // the last pass's hull gaps are within hull_tolerance
  // All of Ipopt's runs, also those whose result was dropped (a retry that did better, a
  // working set's failed re-solve): the effort, where `attempts` are the results.
  double solve_time_s = 0.0;
  double evaluation_time_s = 0.0;  // of it, in the formulation's cost and constraints
  int ipopt_iterations = 0;
  // The formulation of the final discretisation, for verification and output.
  std::shared_ptr<const Formulation> formulation;

  bool usable() const;
  std::string brief_report() const;  // one line: status, t_f, penalty, iterations, time
};

// The options ask for the Lagrangian's exact Hessian (the limited-memory one otherwise).
inline bool uses_exact_hessian(const SolveOptions& o) {
  return o.hessian == Hessian::exact && o.derivatives == Derivatives::exact;
}

}  // namespace saferoute::plan
