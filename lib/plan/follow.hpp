// Receding-horizon replanning, path-follow's loop: the drone flies the current plan while,
// every period of the input's clock, a new plan is made from the drone's state and the
// people's latest positions and velocities, warm-started from the rest of the previous
// plan and solved within a wall-clock budget. A replan that overruns its budget or ends
// without a usable, verified path leaves the previous plan in force (and says why), so
// every commanded state comes from a plan that met every limit.
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "model/model.hpp"
#include "plan/problem.hpp"
#include "plan/solver.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

struct FollowOptions {
  double period_s = 0.2;   // input time between replans
  double budget_s = 0.05;  // wall time per replan
  // Ipopt iterations per replan solve: a bound on the work that, unlike the budget, does
  // not depend on the machine (a warm replan of the tests' crossing takes a median of 26).
  int replan_iterations = 100;
  // Re-solves of a replan's refinement (SolveOptions::max_refinements). None by default:
  // on the benchmark problem with a walking person and the 165-term HMM, replans with the
  // refinement took a median of 39 ms and half overran a 50 ms budget, without it 7 ms (all
  // adopted). The limits and clearances hold exactly either way; what the refinement adds
  // is the penalty's agreement with the dense rule, which each replan's path then lacks.
  int replan_refinements = 0;
  // The last part of the flight is flown on the plan in force: a replan of under a second
  // gains little, and its problem is badly scaled (one at 0.6 s to go took 1200 iterations).
  double final_s = 1.0;
  // A broken stream: a state more than this many periods after the last one, or farther
  // from the plan in force than the drone flies in as many periods at its speed limit (the
  // plan's top speed without one), is not flown on the old plan: a fresh plan is made from
  // that state (no warm start, within recovery_budget_s), and while none can be made the
  // command is to hold (brake to a stop at the acceleration limit where the drone is).
  double max_gap_periods = 10.0;
  double recovery_budget_s = 1.0;
  SolveOptions solve;  // for every solve; replans take one start (the warm one)
};

// One input row: the time, the drone's state and each person's latest head and velocity.
struct Observation {
  double t_s = 0.0;
  Eigen::VectorXd position, velocity;  // the drone, in the planning space (m, m/s)
  std::vector<Human> humans;           // as the problem's, with head_m and velocity_mps now
};

// What a replan did.
struct Replan {
  double t_s = 0.0;
  bool adopted = false;  // its path is the plan now
  std::string outcome;   // "replanned", or why the previous plan stays
  double solve_time_s = 0.0;
  int iterations = 0;
  double duration_s = 0.0;  // the plan's remaining flight time after it (s)
  bool fresh = false;       // a plan from scratch after a broken stream (or a hold)
};

// The replans as CSV (t_s, adopted, solve_time_ms, iterations, remaining_s, outcome), and
// a warning on stderr for each one that kept the previous plan (for a hold, when it
// begins).
class ReplanLog {
 public:
  ReplanLog();
  void record(const Replan& replan);
  const std::string& csv() const { return rows_.text(); }
  std::size_t replans() const { return rows_.rows(); }
  int kept() const { return kept_; }

 private:
  io::CsvWriter rows_;
  int kept_ = 0;
  bool holding_ = false;
};

class Follower {
 public:
  // Plans the whole flight from the problem (no budget): Error(data) if there is no path.
  Follower(Problem problem, const model::ArousalModel* model, FollowOptions options);

  // The observation at t; replans when a period has passed since the last one (and the
  // flight is not over). The returned replan is empty when none was due.
  std::optional<Replan> observe(const Observation& observation);
  // The commanded state at input time t (the plan's, clamped to its end; while holding, the
  // braking from the last state), in the planning space.
  State command(double t_s) const;
  bool holding() const { return holding_; }
  int plans() const { return plans_; }  // how many plans have been in force
  const Problem& problem() const { return base_; }
  double period_s() const { return options_.period_s; }

 private:
  Problem base_;
  const model::ArousalModel* model_;
  FollowOptions options_;
  void adopt(const Summary& solved);
  std::optional<std::string> stream_break(const Observation& o) const;
  std::optional<std::string> person_inside_clearance(const Observation& o) const;
  Replan replan_fresh(const Observation& o, const std::string& why);
  Replan replan_warm(const Observation& o);
  State braking(double t_s) const;

  Trajectory plan_;
  PieceBreaks breaks_;         // the plan's pieces (its formulation's)
  double plan_start_s_ = 0.0;  // input time of the plan's t = 0
  double last_replan_s_ = 0.0;
  double last_seen_s_ = 0.0;  // the last observation's time
  bool started_ = false;
  bool holding_ = false;
  Observation hold_;  // while holding: the last state, braked from
  int plans_ = 1;
};

// The rest of a trajectory from time `elapsed_s` on, as a trajectory of the same degree
// (de Casteljau's split) that starts at `position` with `velocity`: its first two control
// points moved to meet them (the drone is rarely exactly on its plan).
Trajectory remaining(const Trajectory& t, double elapsed_s, const Eigen::VectorXd& position,
                     const Eigen::VectorXd& velocity);

// A plan's pieces (breaks in [0, 1]) on its rest from normalised time s on, renormalised
// to [0, 1], each piece longer than 1 / pieces halved until none is. They partition the old
// pieces' rests, so the rest of a plan that met its rows meets theirs: a piece's
// coefficients on a sub-piece are convex combinations of the piece's.
std::vector<double> rest_breaks(const std::vector<double>& breaks, double s, int pieces);

// The replanner's stream: observations from `in` (CSV: t_s, the drone's x_m, y_m (z_m in
// 3-D), vx_mps, vy_mps (vz_mps), then for each person h = 1, 2, ... of the problem
// h<h>_x_m, h<h>_y_m, h<h>_z_m, h<h>_vx_mps, h<h>_vy_mps, h<h>_vz_mps; without a person's
// columns, the problem's walk), and for each one row on `out`, flushed at once: t_s, plan,
// replanned, the commanded position, velocity and acceleration at t_s + period (world
// frame). Each replan goes to `on_replan` (the tool logs it). Returns the rows written.
std::size_t follow_stream(std::istream& in, const std::string& source, std::ostream& out,
                          Follower& follower, const std::function<void(const Replan&)>& on_replan);

}  // namespace saferoute::plan
