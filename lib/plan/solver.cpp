#include "plan/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/log.hpp"
#include "plan/corridor.hpp"
#include "plan/ipopt_solver.hpp"
#include "plan/nlp_solver.hpp"
#include "plan/refinement.hpp"

namespace saferoute::plan {
namespace {

void log_attempt(const Attempt& a) {
  io::info("start " + std::to_string(a.start) + ": " + a.message + ", " +
           std::to_string(a.iterations) + " iterations, cost " +
           io::format_general(a.cost.total, 8));
}

// A smooth curve from start to goal: the cubic Hermite curve with the boundary velocities
// over `duration_s`, plus `bow` times the bump 16 s^2 (1 - s)^2 along `side` (zero value and
// slope at both ends, 1 in the middle), elevated to the problem's degree.
Trajectory smooth_curve(const Problem& p, double duration_s, double bow,
                        const Eigen::VectorXd& side) {
  bernstein::Points cubic(4, p.dimension);
  cubic.row(0) = p.start.position.transpose();
  cubic.row(1) = (p.start.position + p.start.velocity * duration_s / 3.0).transpose();
  cubic.row(2) = (p.goal.position - p.goal.velocity * duration_s / 3.0).transpose();
  cubic.row(3) = p.goal.position.transpose();
  if (p.degree == 3) return {cubic, duration_s};
  bernstein::Points quartic = bernstein::elevation_matrix(3, 1) * cubic;
  quartic.row(2) += (bow * 8.0 / 3.0) * side.transpose();
  return {bernstein::elevation_matrix(4, p.degree - 4) * quartic, duration_s};
}

}  // namespace

std::vector<Trajectory> initial_guesses(const Problem& p, int count, const SolveOptions& options) {
  std::vector<Trajectory> guesses;
  if (p.initial_guess) {
    const InitialGuess g = elevated(*p.initial_guess, p.degree);
    guesses.push_back({g.control_points, g.duration_s});
  }
  const std::size_t wanted = guesses.size() + static_cast<std::size_t>(count);
  const Eigen::VectorXd chord = p.goal.position - p.start.position;
  const double length = chord.norm();
  // The side to bow to: perpendicular to the chord, horizontal in 3-D.
  Eigen::VectorXd side = Eigen::VectorXd::Zero(p.dimension);
  if (length > 0.0 && (p.dimension == 2 || chord.head(2).norm() > 0.0)) {
    side(0) = -chord(1) / chord.head(2).norm();
    side(1) = chord(0) / chord.head(2).norm();
  } else {
    side(0) = 1.0;
  }
  for (int g = 0; guesses.size() < wanted; ++g) {
    const double bow = (g % 2 == 1 ? 1.0 : -1.0) * ((g + 1) / 2) * options.tuning.bow_fraction *
                       std::max(length, 1.0);
    const auto curve = [&](double duration) { return smooth_curve(p, duration, bow, side); };
    const double duration = least_feasible_duration(
        p, curve, straight_line_time(p, length * (1.0 + std::abs(bow) / std::max(length, 1.0))));
    guesses.push_back(curve(options.tuning.guess_time_factor * duration));
  }
  return guesses;
}

namespace {

// The starts tried when none of initial_guesses' converged: in 2-D a curve along each way
// round the keep-outs, the shortest first (none in 3-D, where the ways do not fly over).
std::vector<Trajectory> corridor_guesses(const Problem& p, const SolveOptions& options) {
  std::vector<Trajectory> guesses;
  if (p.dimension != 2) return guesses;
  for (const Way& way : find_corridors(p).ways)
    guesses.push_back(curve_along(p, way, options.tuning.guess_time_factor));
  return guesses;
}

// What the stages of one solve() share.
struct Session {
  const Problem& problem;
  const model::ArousalModel* model;
  const SolveOptions& options;
  // Solvers are reused: setting one up costs about as much as a small solve. `app` has
  // the options' Hessian; `fallback` is the limited-memory one.
  std::unique_ptr<NlpSolver> app, fallback;
  int iteration_limit;                   // app's
  std::shared_ptr<const Formulation> f;  // the current discretisation
  Summary summary;
  bool found = false;  // a start converged

  std::shared_ptr<const Formulation> formulation(const Discretisation& d) const {
    return std::make_shared<const Formulation>(*f, d);
  }
  void record(const Attempt& a) {
    if (options.verbose) log_attempt(a);
    summary.attempts.push_back(a);
  }
  // from_solution: the warm application, and with `duals` Ipopt's warm start from them.
  // cap > 0: at most that many iterations, and no limited-memory retry.
  Attempt attempt(const Formulation& on, const Trajectory& from, int start,
                  const Screening& screening, bool from_solution, const Duals* duals = nullptr,
                  int cap = 0);
  Attempt complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a,
                               const Trajectory* guess = nullptr);
  // Every Ipopt run counts in the summary's effort, also those whose result is dropped.
  // Past the deadline no run starts: Ipopt's set-up and first factorisation cost a few
  // milliseconds before its first iteration could stop it.
  Attempt run(NlpSolver& solver, const Formulation& on, const Trajectory& from, int start,
              BarrierStart barrier, const Screening& screening, const Duals* duals,
              int max_iterations) {
    if (options.deadline && std::chrono::steady_clock::now() > *options.deadline) {
      Attempt late;
      late.start = start;
      late.termination = Termination::time_limit;
      late.message = "time_limit (not started: the deadline had passed)";
      late.trajectory = from;
      return late;
    }
    Attempt a = solver.run(on, on.pack(from), start, barrier, screening, duals, max_iterations);
    summary.solve_time_s += a.solve_time_s;
    summary.evaluation_time_s += a.evaluation_time_s;
    summary.ipopt_iterations += a.iterations;
    return a;
  }
};

// A later solve of the same start counts the iterations and time of the earlier ones.
void add_effort(Attempt& later, const Attempt& earlier) {
  later.iterations += earlier.iterations;
  later.solve_time_s += earlier.solve_time_s;
  later.evaluation_time_s += earlier.evaluation_time_s;
}

// A solve that the exact Hessian does not bring to convergence within
// SolveTuning::exact_hessian_patience iterations is done again with the limited-memory
// one: with a cubic arousal model, or with the acceleration limit's t_f^4 term, the
// Lagrangian can be so indefinite that Ipopt's regularisation stalls (measured: rest to
// rest over 10 m, |a| <= 1, N = 12, 16, 24 and 40; the intersection problem with the HMM
// of `make bench`).
Attempt Session::attempt(const Formulation& on, const Trajectory& from, int start,
                         const Screening& screening, bool from_solution, const Duals* duals,
                         int cap) {
  const Duals* multipliers = from_solution ? duals : nullptr;
  const BarrierStart barrier = multipliers != nullptr ? BarrierStart::point_and_multipliers
                               : from_solution        ? BarrierStart::point
                                                      : BarrierStart::guess;
  Attempt a = run(*app, on, from, start, barrier, screening, multipliers,
                  cap > 0 ? std::min(cap, iteration_limit) : iteration_limit);
  if (a.usable() || a.termination == Termination::abandoned ||
      a.termination == Termination::time_limit || cap > 0 || !uses_exact_hessian(options))
    return a;
  SolveOptions limited = options;
  limited.hessian = Hessian::limited_memory;
  if (!fallback) fallback = make_ipopt_solver(limited);
  Attempt retry = run(*fallback, on, from, start, BarrierStart::guess, screening, nullptr,
                      limited.max_iterations);
  add_effort(retry, a);
  retry.message += "; with the exact Hessian: " + a.message;
  return retry;
}

// Solves again, from the attempt's own solution, with the rows its solution comes near,
// until the working set holds every such row; then the attempt must meet every row. The
// warm re-solve may take as many iterations as the solve it completes (at least
// SolveTuning::least_pass_iterations) and has no limited-memory retry. One that fails is
// done once with every row imposed, and that ends the rounds (the set is then complete: a
// random scene went round eight times between the same two sets, 5 s of its 6). That
// solve is not capped (capped, it cost a refined scene its refinement: the scene kept a
// cost 100 times higher), and it starts from `guess`, the start's own, when given: a
// solution that crossed an obstacle whose rows were left out is a poor point to start
// from, and warm from it the restoration phase failed (random 3-D scenes with the HMM);
// else (a refinement) from the solution.
Attempt Session::complete_working_set(std::shared_ptr<const Formulation>& on, Attempt a,
                                      const Trajectory* guess) {
  const int cap = std::max(options.tuning.least_pass_iterations, a.iterations);
  for (int round = 0; round < 8 && a.usable(); ++round) {
    auto rows = near_rows(*on, {on->pack(a.trajectory)}, options);
    if (rows == on->discretisation().working_rows) break;
    Discretisation d = on->discretisation();
    d.working_rows = std::move(rows);
    auto larger = formulation(d);
    Attempt again = attempt(*larger, a.trajectory, a.start, {}, true, &a.duals, cap);
    const bool every_row = !again.usable();
    if (every_row) {
      d.working_rows.clear();
      larger = formulation(d);
      Attempt all = guess != nullptr ? attempt(*larger, *guess, a.start, {}, false)
                                     : attempt(*larger, a.trajectory, a.start, {}, true);
      add_effort(all, again);
      again = std::move(all);
    }
    add_effort(again, a);
    a = std::move(again);
    on = larger;
    if (every_row) break;
  }
  if (a.usable() &&
      !feasible_everywhere(*on, on->pack(a.trajectory), options.tuning.feasibility_tolerance)) {
    a.termination = Termination::infeasible;
    a.message += ", rows outside the working set not met";
  }
  return a;
}

// The first discretisation: the clearance rows near any start, and, when the problem has
// its own guess (it may come from a refined solve), the equal derivative pieces it needs
// to show that it meets its limits.
void first_formulation(Session& session, const std::vector<Trajectory>& guesses,
                       bool own_guess_first) {
  Discretisation d;
  d.margin = session.options.tuning.constraint_margin;
  set_breaks(d, session.options.start.breaks);
  std::vector<Eigen::VectorXd> starts;
  for (const Trajectory& g : guesses) starts.push_back(session.f->pack(g));
  d.working_rows = near_rows(*session.f, starts, session.options);
  session.f = session.formulation(d);
  if (!own_guess_first) return;
  const double tolerance = session.options.tuning.feasibility_tolerance;
  for (int pieces = 2; pieces <= session.options.tuning.max_derivative_pieces; pieces *= 2) {
    if (feasible_everywhere(*session.f, session.f->pack(guesses.front()), tolerance)) return;
    Discretisation finer = d;
    finer.speed_breaks = finer.acceleration_breaks = uniform_breaks(pieces);
    auto candidate = session.formulation(finer);
    if (feasible_everywhere(*candidate, candidate->pack(guesses.front()), tolerance))
      session.f = candidate;
  }
}

// The order in which to try the guesses: the problem's own first, then the others from the
// least violation of any constraint (scaled; within `tolerance`, none) to the most, ties by
// cost. A guess that meets
// every limit mostly converges in a few iterations and gives the screening its incumbent
// early; the straight line through an obstacle is tried last.
std::vector<int> screening_order(const Formulation& f, const std::vector<Trajectory>& guesses,
                                 bool own_first, double tolerance) {
  std::vector<std::pair<double, double>> keys;
  for (const Trajectory& g : guesses) {
    const Eigen::VectorXd x = f.pack(g);
    // Violations within the feasibility tolerance are rounding (1e-13 on the intersection's
    // guesses): they tie, and the cost decides (sorted by them, the guess of cost 3.5e5 went
    // first and wandered for 141 iterations to the optimum the straight line reaches in 13).
    const double v = violation(f, x);
    keys.emplace_back(v <= tolerance ? 0.0 : v, f.cost(x).total);
  }
  std::vector<int> order(guesses.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin() + (own_first ? 1 : 0), order.end(),
                   [&](int a, int b) { return keys[a] < keys[b]; });
  return order;
}

// The problem's own guess solved with the warm barrier (StartContext::warm_initial_guess).
bool own_guess_is_warm(const Session& session) {
  return session.options.start.warm_initial_guess && session.problem.initial_guess.has_value();
}

// Every start, numbered from `first_start`; the usable one of least cost is the best.
// `own_guess_first`: guesses[0] is the problem's own initial guess.
void run_starts(Session& session, const std::vector<Trajectory>& guesses,
                const std::optional<Attempt>& kept, bool own_guess_first, int first_start) {
  const SolveOptions& o = session.options;
  Screening screening{std::nullopt, o.tuning.screening_iterations, o.tuning.screening_ratio,
                      o.tuning.screening_infeasibility, o.tuning.screening_infeasible_iterations};
  if (kept) screening.incumbent = kept->cost.total;
  Summary& s = session.summary;
  for (int g :
       screening_order(*session.f, guesses, own_guess_first, o.tuning.feasibility_tolerance)) {
    const bool warm = g == 0 && own_guess_first && own_guess_is_warm(session);
    Attempt a = session.complete_working_set(
        session.f, session.attempt(*session.f, guesses[g], first_start + g, screening, warm),
        warm ? nullptr : &guesses[g]);
    session.record(a);
    if (a.usable() && (!session.found || a.cost.total < s.best.cost.total)) {
      s.best = a;
      session.found = true;
    } else if (!session.found) {
      s.best = a;
    }
    if (a.usable())
      screening.incumbent = std::min(screening.incumbent.value_or(INFINITY), a.cost.total);
  }
}

// Never worse than a feasible initial guess: when no start beats it, a warm solve from it
// usually improves it; else it is returned itself.
void keep_or_polish(Session& session, const Attempt& kept) {
  Summary& s = session.summary;
  if (session.found && kept.cost.total >= s.best.cost.total) return;
  Attempt polished = session.complete_working_set(
      session.f, session.attempt(*session.f, kept.trajectory, -1, {}, true));
  session.record(polished);
  const bool better = polished.usable() && polished.cost.total <= kept.cost.total;
  s.best = better ? polished : kept;
  if (!better) {
    io::warn(
        std::string(session.found ? "every start ended worse than " : "no start converged from ") +
        session.options.start.initial_guess_name + ": returning it");
  }
}

// Until the penalty agrees with the dense rule, the cap holds between nodes and the hulls
// are tight: refine the discretisation and solve again from the best solution.
void refine(Session& session) {
  Summary& s = session.summary;
  const SolveOptions& o = session.options;
  bool solved = true;  // the pass's path was solved for on its discretisation
  // Each re-solve may take as many iterations as the solve it refines took (at least
  // SolveTuning::least_pass_iterations): the last solution meets every refined row, so a
  // pass that does not converge by then ends the refinement with that solution, which
  // costs less than the tail it cuts.
  // (The limited-memory Hessian, a comparison, needs many more iterations: uncapped.)
  const int cap =
      uses_exact_hessian(o) ? std::max(o.tuning.least_pass_iterations, s.best.iterations) : 0;
  for (int pass = 0;; ++pass) {
    Refinement r = measure(*session.f, s.best, o);
    if (!solved) r.iterations = 0;
    s.refinements.push_back(r);
    s.penalty_agrees = penalty_agrees(session.problem, r, o);
    s.hulls_tight = hulls_tight(r);
    if ((s.penalty_agrees && s.hulls_tight) || pass == o.max_refinements) return;
    auto next = session.formulation(refined(*session.f, s.best, r, o));
    // Split derivative pieces give slack that the next solution spends: it moves, and a
    // start with Ipopt's usual barrier does better than the warm one (rest to rest, N = 10
    // to 40: 23 to 34 iterations in all against 33 to 84 from the multipliers with the
    // adaptive barrier, and up to 230 with a fixed one, measured). A refined quadrature or
    // cap moves it little: the warm start keeps it near.
    const Discretisation& now = session.f->discretisation();
    const Discretisation& then = next->discretisation();
    const bool moves = now.speed_breaks != then.speed_breaks ||
                       now.acceleration_breaks != then.acceleration_breaks;
    // When only the pieces split, the last solution may still be optimal (rest to rest at
    // N = 5: the second split keeps it); a refined penalty rule or cap moves the cost and
    // its rows, and the check costs more than the warm re-solve it might save (19 ms on
    // the intersection at N = 40 against a 5-iteration re-solve).
    const bool only_pieces = moves && now.penalty_rule.breaks == then.penalty_rule.breaks &&
                             now.penalty_rule.panel_nodes == then.penalty_rule.panel_nodes &&
                             now.cap_peaks == then.cap_peaks;
    const Eigen::VectorXd from_point = next->pack(s.best.trajectory);
    Duals duals;
    if (only_pieces && feasible_everywhere(*next, from_point, o.tuning.feasibility_tolerance) &&
        stationary(*next, from_point, o.tuning.active_tolerance, o.tuning.stationarity_tolerance,
                   duals)) {
      s.best.cost = next->cost(from_point);
      s.best.duals = std::move(duals);
      session.f = next;
      solved = false;
      continue;
    }
    solved = true;
    Attempt a =
        session.attempt(*next, s.best.trajectory, s.best.start, {}, !moves, &s.best.duals, cap);
    // The last solution meets the refined rows too: a re-solve that ends worse than it
    // has left its basin (measured on a test problem: 7.97 to 9.10) and is done again warm.
    const double from = next->cost(from_point).total;
    if (moves && (!a.usable() || a.cost.total > from)) {
      Attempt warm =
          session.attempt(*next, s.best.trajectory, s.best.start, {}, true, &s.best.duals, cap);
      add_effort(warm, a);
      if (warm.usable() && (!a.usable() || warm.cost.total < a.cost.total)) a = std::move(warm);
    }
    a = session.complete_working_set(next, std::move(a));
    session.record(a);
    if (!a.usable()) return;  // the last pass's figures stand, with its disagreement
    s.best = std::move(a);
    session.f = next;
  }
}

// One solve at the problem's own degree: the starts, the initial guess kept if no start
// beats it, the refinement.
Summary solve_at_degree(const Problem& problem, const model::ArousalModel* model,
                        const SolveOptions& options) {
  Discretisation plain;
  plain.margin = options.tuning.constraint_margin;
  set_breaks(plain, options.start.breaks);
  SolveOptions patient = options;
  if (uses_exact_hessian(options))
    patient.max_iterations =
        std::min(options.max_iterations, options.tuning.exact_hessian_patience);
  Session session{problem,
                  model,
                  options,
                  make_ipopt_solver(patient),
                  {},
                  patient.max_iterations,
                  std::make_shared<const Formulation>(problem, model, plain),
                  {}};
  check_cap_at_endpoints(*session.f);
  // Whether any way exists (the first way only: the others are searched for if needed).
  CorridorOptions first_way;
  first_way.ways = 1;
  if (const CorridorSearch search = find_corridors(problem, first_way); search.blocked) {
    Summary& s = session.summary;
    s.termination = s.best.termination = Termination::no_corridor;
    s.message = s.best.message = search.reason;
    s.formulation = session.f;
    return std::move(s);
  }
  const bool own_guess = problem.initial_guess.has_value();
  const std::vector<Trajectory> guesses =
      initial_guesses(problem, std::max(1, options.starts), options);
  first_formulation(session, guesses, own_guess);
  // The problem's own initial guess, if it already meets every constraint, is a result
  // that no start may make worse.
  std::optional<Attempt> kept;
  const Eigen::VectorXd guess = session.f->pack(guesses.front());
  if (problem.initial_guess &&
      feasible_everywhere(*session.f, guess, options.tuning.feasibility_tolerance)) {
    kept = Attempt{-1,
                   Termination::kept_initial_guess,
                   options.start.initial_guess_name,
                   0,
                   0.0,
                   0.0,
                   session.f->cost(guess),
                   guesses.front(),
                   {}};
  }
  run_starts(session, guesses, kept, own_guess, 0);
  // No start converged (and time is left): the ways round the keep-outs, each from its own
  // curve, numbered after the other starts. They are not the first starts: where the straight line
  // is free, or nearly (the grown discs block it more often than the clearances), the smooth curves
  // converged in fewer iterations on random scenes (docs/performance.md).
  const bool out_of_time = options.deadline && std::chrono::steady_clock::now() > *options.deadline;
  if (!session.found && !kept && !out_of_time) {
    const std::vector<Trajectory> ways = corridor_guesses(problem, options);
    if (!ways.empty()) {
      first_formulation(session, ways, false);
      run_starts(session, ways, std::nullopt, false, static_cast<int>(guesses.size()));
    }
  }
  if (kept) keep_or_polish(session, *kept);
  if (session.summary.best.usable()) refine(session);
  Summary& s = session.summary;
  s.termination = s.best.termination;
  s.message = s.best.message;
  s.formulation = session.f;
  for (Attempt& a : s.attempts) a.degree = problem.degree;
  s.best.degree = problem.degree;
  return std::move(s);
}

// `later` with the attempts and times of `earlier` before its own.
void prepend_effort(Summary& later, const Summary& earlier) {
  later.attempts.insert(later.attempts.begin(), earlier.attempts.begin(), earlier.attempts.end());
  later.solve_time_s += earlier.solve_time_s;
  later.evaluation_time_s += earlier.evaluation_time_s;
  later.ipopt_iterations += earlier.ipopt_iterations;
}

bool continues_from_lower_degree(const Problem& p, const SolveOptions& o) {
  return o.continuation_degree > 0 && p.degree >= 2 * o.continuation_degree && !p.initial_guess &&
         p.needs_model();
}

}  // namespace

Summary solve(const Problem& problem, const model::ArousalModel* model,
              const SolveOptions& options) {
  if (std::string why; !options.validate(&why)) io::fail_usage("invalid solve options: " + why);
  if (!continues_from_lower_degree(problem, options))
    return solve_at_degree(problem, model, options);
  // The starts at the lower degree, then one start at the problem's degree from its
  // optimum as the initial guess (elevated: the same curve, so the result is never worse);
  // if either fails, every start at the problem's degree.
  Problem lower = problem;
  lower.degree = options.continuation_degree;
  Summary earlier = solve_at_degree(lower, model, options);
  if (earlier.usable()) {
    SolveOptions one = options;
    one.starts = 1;
    // On the lower degree's pieces: elevated, each piece's control points are convex
    // combinations of its old ones, so the optimum meets those rows as it did. The equal
    // pieces that first_formulation would find for it are finer: three trees at N = 40
    // started with 16 speed and 16 acceleration pieces (1,232 rows, 505 ms) where the
    // degree-10 optimum's 6 and 8 (about 400 rows, 200 ms) are as tight (measured).
    one.start.breaks = breaks_of(earlier.formulation->discretisation());
    one.start.initial_guess_name =
        "the degree-" + std::to_string(options.continuation_degree) + " optimum (elevated)";
    Problem finer = problem;
    finer.initial_guess =
        InitialGuess{earlier.best.trajectory.control_points, earlier.best.trajectory.duration_s};
    Summary fine = solve_at_degree(finer, model, one);
    prepend_effort(fine, earlier);
    if (fine.usable()) return fine;
    earlier = std::move(fine);
  }
  Summary direct = solve_at_degree(problem, model, options);
  prepend_effort(direct, earlier);
  return direct;
}

}  // namespace saferoute::plan
