#include "plan/follow.hpp"

#include <algorithm>
#include <chrono>
#include <ostream>

#include "bernstein/bernstein.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/log.hpp"
#include "plan/verify.hpp"

namespace saferoute::plan {
namespace {

// Why a replan's result cannot be flown, or nothing: it must have been reached within the
// budget and keep every limit on the continuous curve.
std::optional<std::string> unsound(const Summary& s) {
  for (const Attempt& a : s.attempts)
    if (a.termination == Termination::time_limit) return "over the time budget (" + a.message + ")";
  if (!s.usable()) return s.message;
  if (!verify(*s.formulation, s.best.trajectory, Checks::limits).limits_hold)
    return "its path breaks a limit";
  return std::nullopt;
}

}  // namespace

Trajectory remaining(const Trajectory& t, double elapsed_s, const Eigen::VectorXd& position,
                     const Eigen::VectorXd& velocity) {
  const int n = t.degree();
  const double s = std::clamp(elapsed_s / t.duration_s, 0.0, 1.0);
  Trajectory rest{bernstein::split_matrices(n, s).right * t.control_points,
                  t.duration_s * (1.0 - s)};
  // The boundary conditions of the replan: P_0 = the position, N (P_1 - P_0) = v t_f.
  rest.control_points.row(0) = position.transpose();
  rest.control_points.row(1) = (position + velocity * rest.duration_s / n).transpose();
  return rest;
}

std::vector<double> rest_breaks(const std::vector<double>& breaks, double s, int pieces) {
  std::vector<double> out{0.0};
  for (double b : breaks)
    if (b > s + 1e-9 && b < 1.0) out.push_back((b - s) / (1.0 - s));
  out.push_back(1.0);
  for (std::size_t i = 0; i + 1 < out.size();) {
    if (out[i + 1] - out[i] > (1.0 + 1e-9) / pieces)
      out.insert(out.begin() + static_cast<std::ptrdiff_t>(i) + 1, 0.5 * (out[i] + out[i + 1]));
    else
      ++i;
  }
  return out;
}

Follower::Follower(Problem problem, const model::ArousalModel* model, FollowOptions options)
    : base_(std::move(problem)), model_(model), options_(std::move(options)) {
  const Summary first = solve(base_, model_, options_.solve);
  if (const auto why = unsound(first)) io::fail_data("no path for the problem: " + *why);
  adopt(first);
}

void Follower::adopt(const Summary& s) {
  plan_ = s.best.trajectory;
  breaks_ = breaks_of(s.formulation->discretisation());
}

std::optional<std::string> Follower::stream_break(const Observation& o) const {
  const double max_gap_s = options_.max_gap_periods * options_.period_s;
  if (o.t_s - last_seen_s_ > max_gap_s) {
    return "a gap of " + io::format_general(o.t_s - last_seen_s_, 6) +
           " s in the stream (more than " + io::format_general(options_.max_gap_periods, 6) +
           " periods)";
  }
  double speed = base_.max_speed_mps.value_or(0.0);
  if (!base_.max_speed_mps) {
    const bernstein::Points v = plan_.velocity_points();
    for (Eigen::Index k = 0; k < v.rows(); ++k) speed = std::max(speed, v.row(k).norm());
  }
  const double elapsed = o.t_s - plan_start_s_;
  const Eigen::VectorXd planned =
      StateEvaluator(plan_, false).at(std::clamp(elapsed / plan_.duration_s, 0.0, 1.0)).position;
  const double off = (o.position - planned).norm();
  if (off > speed * max_gap_s) {
    return "the drone is " + io::format_general(off, 4) + " m from the plan in force (more than " +
           io::format_general(speed * max_gap_s, 4) + " m, " +
           io::format_general(options_.max_gap_periods, 6) + " periods at " +
           io::format_general(speed, 4) + " m/s)";
  }
  return std::nullopt;
}

std::optional<std::string> Follower::person_inside_clearance(const Observation& o) const {
  const Eigen::Vector3d drone = to_world(base_, o.position, false);
  for (std::size_t h = 0; h < o.humans.size(); ++h) {
    const double d = (drone - o.humans[h].head_m).norm();
    if (d < o.humans[h].clearance_m) {
      return "person " + std::to_string(h + 1) + " is " + io::format_general(d, 3) +
             " m from the drone, inside their " + io::format_general(o.humans[h].clearance_m, 3) +
             " m clearance: no plan can start there";
    }
  }
  return std::nullopt;
}

std::optional<Replan> Follower::observe(const Observation& o) {
  if (!started_) {  // the plan's t = 0 is the first observation's time
    started_ = true;
    plan_start_s_ = last_replan_s_ = last_seen_s_ = o.t_s;
    if (const auto why = stream_break(o)) return replan_fresh(o, "the first state: " + *why);
    return std::nullopt;
  }
  const std::optional<std::string> broken = stream_break(o);
  last_seen_s_ = o.t_s;
  if (holding_) {
    hold_ = o;  // brake from where the drone is now
    if (o.t_s - last_replan_s_ < options_.period_s - 1e-9) return std::nullopt;
    return replan_fresh(o, "holding");
  }
  if (broken) return replan_fresh(o, *broken);
  const double elapsed = o.t_s - plan_start_s_;
  // Replans are due every period (to a nanosecond, as input clocks are decimal) until the
  // flight's final part.
  if (o.t_s - last_replan_s_ < options_.period_s - 1e-9 ||
      plan_.duration_s - elapsed < std::max(options_.period_s, options_.final_s))
    return std::nullopt;
  return replan_warm(o);
}

Replan Follower::replan_warm(const Observation& o) {
  last_replan_s_ = o.t_s;
  const double elapsed = o.t_s - plan_start_s_;
  Replan r;
  r.t_s = o.t_s;
  // A start inside a clearance has no plan, and a head at the drone's position has no
  // direction to move away in (the solver would meet 0/0).
  if (const auto why = person_inside_clearance(o)) {
    r.outcome = "kept the previous plan: " + *why;
    r.duration_s = plan_.duration_s - elapsed;
    return r;
  }
  Problem p = base_;
  p.start = {o.position, o.velocity};
  p.humans = o.humans;
  const Trajectory rest = remaining(plan_, elapsed, o.position, o.velocity);
  p.initial_guess = InitialGuess{rest.control_points, rest.duration_s};
  SolveOptions solve_options = options_.solve;
  solve_options.starts = 1;
  solve_options.max_iterations = std::min(solve_options.max_iterations, options_.replan_iterations);
  solve_options.start.warm_initial_guess = true;
  // The plan's own pieces on the rest of the flight: the rest of the plan meets their rows
  // (where the drone is on it), and the pieces that its refinement split stay split.
  const double flown = std::clamp(elapsed / plan_.duration_s, 0.0, 1.0);
  solve_options.start.breaks = {rest_breaks(breaks_.clearance, flown, base_.clearance_pieces),
                                rest_breaks(breaks_.speed, flown, base_.derivative_pieces),
                                rest_breaks(breaks_.acceleration, flown, base_.derivative_pieces)};
  solve_options.max_refinements = options_.replan_refinements;
  solve_options.start.initial_guess_name = "the rest of the previous plan";
  const auto began = std::chrono::steady_clock::now();
  solve_options.deadline = time_after(began, options_.budget_s);

  const auto wall_s = [&] {  // since the replan began
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  };
  try {
    const Summary s = solve(p, model_, solve_options);
    r.iterations = s.ipopt_iterations;
    std::optional<std::string> why = unsound(s);
    r.solve_time_s = wall_s();
    // The deadline stops Ipopt, not the set-up and the checks around it.
    if (!why && r.solve_time_s > options_.budget_s) why = "over the time budget";
    r.adopted = !why;
    if (r.adopted) {
      adopt(s);
      plan_start_s_ = o.t_s;
      ++plans_;
      r.outcome = "replanned";
    } else {
      r.outcome = "kept the previous plan: " + *why;
    }
  } catch (const io::Error& e) {  // a state no plan can start from (inside a clearance)
    r.solve_time_s = wall_s();
    r.outcome = std::string("kept the previous plan: ") + e.what();
  }
  r.duration_s = plan_.duration_s - (o.t_s - plan_start_s_);
  return r;
}

Replan Follower::replan_fresh(const Observation& o, const std::string& why) {
  last_replan_s_ = o.t_s;
  if (!holding_)
    io::warn("t = " + io::format_general(o.t_s, 6) + " s: " + why + ": the old plan is dropped");
  Replan r;
  r.t_s = o.t_s;
  r.fresh = true;
  std::string failure;
  if (const auto inside = person_inside_clearance(o)) {
    failure = *inside;
  } else {
    Problem p = base_;
    p.start = {o.position, o.velocity};
    p.humans = o.humans;
    p.initial_guess.reset();
    SolveOptions solve_options = options_.solve;
    const auto began = std::chrono::steady_clock::now();
    solve_options.deadline = time_after(began, options_.recovery_budget_s);
    try {
      const Summary s = solve(p, model_, solve_options);
      r.iterations = s.ipopt_iterations;
      if (const auto unsound_because = unsound(s)) failure = *unsound_because;
      if (failure.empty()) {
        adopt(s);
        plan_start_s_ = o.t_s;
        ++plans_;
      }
    } catch (const io::Error& e) {
      failure = e.what();
    }
    r.solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  }
  r.adopted = failure.empty();
  if (r.adopted) {
    if (holding_)
      io::warn("t = " + io::format_general(o.t_s, 6) + " s: a fresh plan ends the hold");
    holding_ = false;
    r.outcome = "planned afresh: " + why;
    r.duration_s = plan_.duration_s;
    return r;
  }
  holding_ = true;
  hold_ = o;
  r.outcome =
      "holding (braking to a stop where the drone is): " + why + "; no fresh plan: " + failure;
  return r;
}

ReplanLog::ReplanLog()
    : rows_({{"t_s", 6},
             {"adopted", 0},
             {"solve_time_ms", 3},
             {"iterations", 0},
             {"remaining_s", 6},
             {"outcome", 0}}) {}

void ReplanLog::record(const Replan& r) {
  rows_.add(r.t_s).add(r.adopted ? 1 : 0).add(r.solve_time_s * 1e3).add(r.iterations);
  rows_.add(r.duration_s).add(r.outcome);
  rows_.end_row();
  const bool was_holding = holding_;
  holding_ = r.fresh && !r.adopted;
  if (r.adopted) return;
  ++kept_;
  if (!was_holding || !holding_)  // a hold is told when it begins, not at every period
    io::warn("t = " + io::format_general(r.t_s, 6) + " s: " + r.outcome);
}

State Follower::command(double t_s) const {
  if (holding_) return braking(t_s);
  const StateEvaluator states(plan_, true);
  return states.at((t_s - plan_start_s_) / plan_.duration_s);
}

State Follower::braking(double t_s) const {
  // Along the velocity at the acceleration limit from the last state (at once without a
  // limit): a command the drone can follow from where it is.
  const Eigen::Index n = hold_.velocity.size();
  const double speed = hold_.velocity.norm();
  State c{hold_.position, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), t_s};
  if (speed == 0.0 || !base_.max_acceleration_mps2) return c;
  const double a = *base_.max_acceleration_mps2;
  const Eigen::VectorXd direction = hold_.velocity / speed;
  const double elapsed = std::max(0.0, t_s - hold_.t_s), stop_s = speed / a;
  const double tau = std::min(elapsed, stop_s);
  c.position += direction * (speed * tau - 0.5 * a * tau * tau);
  c.velocity = direction * (speed - a * tau);
  if (elapsed < stop_s) c.acceleration = -a * direction;
  return c;
}

namespace {

// The columns of an observation row, checked once against the header.
struct ObservationColumns {
  int dimension;
  std::vector<bool> tracked;  // per person: the row gives their head and velocity

  ObservationColumns(const io::CsvTable& header, const Problem& p) : dimension(p.dimension) {
    for (const std::string& name : state_names()) header.column_index(name);  // required
    for (std::size_t h = 1; h <= p.humans.size(); ++h) {
      const std::vector<std::string> names = human_names(h);
      tracked.push_back(header.has_column(names.front()));
      if (tracked.back())
        for (const std::string& name : names) header.column_index(name);
    }
  }
  std::vector<std::string> state_names() const {
    if (dimension == 3) return {"t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps"};
    return {"t_s", "x_m", "y_m", "vx_mps", "vy_mps"};
  }
  static std::vector<std::string> human_names(std::size_t h) {
    const std::string p = "h" + std::to_string(h) + "_";
    return {p + "x_m", p + "y_m", p + "z_m", p + "vx_mps", p + "vy_mps", p + "vz_mps"};
  }

  // `first_t_s`: the stream's first time, where the problem's walks start (none: this row's).
  Observation read(const io::CsvTable& row, const Problem& p,
                   std::optional<double> first_t_s) const {
    const auto number = [&](const std::string& name, const io::Range& range) {
      return row.numbers(name, range).front();
    };
    Observation o;
    o.t_s = number("t_s", io::range::time);
    o.position = Eigen::VectorXd(dimension);
    o.velocity = Eigen::VectorXd(dimension);
    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < dimension; ++a) {
      o.position(a) = number(std::string(axes[a]) + "_m", io::range::position);
      o.velocity(a) = number("v" + std::string(axes[a]) + "_mps", io::range::velocity);
    }
    for (std::size_t h = 0; h < p.humans.size(); ++h) {
      if (tracked[h]) {
        const std::vector<std::string> names = human_names(h + 1);
        Eigen::Vector3d head, velocity;
        for (int a = 0; a < 3; ++a) {
          head(a) = number(names[static_cast<std::size_t>(a)], io::range::position);
          velocity(a) = number(names[static_cast<std::size_t>(3 + a)], io::range::velocity);
        }
        if (dimension == 2) velocity.z() = 0.0;  // the plane's constant height
        o.humans.push_back(p.humans[h].observed(head, velocity));
      } else {
        o.humans.push_back(p.humans[h].after(o.t_s - first_t_s.value_or(o.t_s)));  // its walk
      }
    }
    return o;
  }
};

const std::vector<io::CsvColumn> kCommandColumns{
    {"t_s", 6},    {"plan", 0},   {"replanned", 0}, {"x_m", 6},     {"y_m", 6},     {"z_m", 6},
    {"vx_mps", 6}, {"vy_mps", 6}, {"vz_mps", 6},    {"ax_mps2", 6}, {"ay_mps2", 6}, {"az_mps2", 6}};

}  // namespace

std::size_t follow_stream(std::istream& in, const std::string& source, std::ostream& out,
                          Follower& follower, const std::function<void(const Replan&)>& on_replan) {
  const Problem& p = follower.problem();
  io::CsvStream rows(in, source);
  const ObservationColumns columns(rows.header(), p);
  const double period = follower.period_s();
  out << io::CsvWriter(kCommandColumns).text() << std::flush;
  std::size_t count = 0;
  std::optional<double> first_t_s;
  double last_t_s = 0.0;
  while (const std::optional<io::CsvTable> row = rows.next()) {
    const Observation o = columns.read(*row, p, first_t_s);
    if (!first_t_s) first_t_s = o.t_s;
    if (count > 0 && !(o.t_s > last_t_s))
      io::fail_data("t_s does not increase", row->location(0, row->column_index("t_s")));
    last_t_s = o.t_s;
    const std::optional<Replan> replan = follower.observe(o);
    if (replan) on_replan(*replan);
    const State c = follower.command(o.t_s + period);
    io::CsvWriter w(kCommandColumns, false);
    w.add(o.t_s).add(follower.plans()).add(replan && replan->adopted ? 1 : 0);
    for (const Eigen::VectorXd* v : {&c.position, &c.velocity, &c.acceleration}) {
      const Eigen::Vector3d world = to_world(p, *v, v != &c.position);
      for (int a = 0; a < 3; ++a) w.add(world(a));
    }
    w.end_row();
    rows.answer(out, w.text());
    ++count;
  }
  return count;
}

}  // namespace saferoute::plan
