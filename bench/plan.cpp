// path-plan's solve times and convergence tables for `make bench` (scripts/bench):
// Markdown on stdout. Usage: saferoute_plan_bench MODEL.json PROBLEM.json [MODEL2 PROBLEM2]
// (the second pair: a problem with obstacles across the path, for the growth with N).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "model/model_json.hpp"
#include "plan/formulation.hpp"
#include "plan/solver.hpp"
#include "plan/verify.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

constexpr int kRuns = 5;

struct Timing {
  double median_ms, min_ms, max_ms;
  int iterations;
  bool solved;
  double duration_s;
  double evaluation_share;  // of the solve time, in the formulation's evaluations
};

Timing time_solve(const Problem& p, const model::ArousalModel* m, SolveOptions options) {
  std::vector<double> ms;
  Summary r;
  for (int i = 0; i < kRuns; ++i) {
    const auto began = std::chrono::steady_clock::now();
    r = solve(p, m, options);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[kRuns / 2],
          ms.front(),
          ms.back(),
          r.ipopt_iterations,
          r.usable(),
          r.best.trajectory.duration_s,
          r.solve_time_s > 0.0 ? r.evaluation_time_s / r.solve_time_s : 0.0};
}

void row(const std::string& name, const Timing& t) {
  std::printf("| %s | %.1f | %.1f | %.1f | %d | %s | %.3f | %.0f%% |\n", name.c_str(), t.median_ms,
              t.min_ms, t.max_ms, t.iterations, t.solved ? "yes" : "no", t.duration_s,
              100.0 * t.evaluation_share);
}

void header(const std::string& first) {
  std::printf("| %s | median ms | min | max | iterations | solved | t_f (s) | evaluations |\n",
              first.c_str());
  std::printf("|---|---:|---:|---:|---:|---|---:|---:|\n");
}

Problem line(const std::string& limits, double length) {
  return problem_from_json(
      io::parse_json(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [)" +
                         std::to_string(length) + R"(, 0]}, "limits": )" + limits + "}",
                     "line"),
      "line");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: saferoute_plan_bench MODEL.json PROBLEM.json [MODEL2 PROBLEM2]\n");
    return 64;
  }
  const model::ArousalModel m = model::read_model(argv[1]);
  const Problem base = read_problem(argv[2]);
  SolveOptions one;
  one.starts = 1;
  // A warm process, as a planner that replans is: the first solves of a cold one ran 1.7
  // times slower (22.5 ms against 13.5 ms for the same problem later in the same run).
  for (const auto began = std::chrono::steady_clock::now();
       std::chrono::steady_clock::now() - began < std::chrono::seconds(1);)
    solve(base, &m, one);

  std::printf(
      "### The benchmark problem: degree 10, 2-D, one human (HMM, %zu terms), 3 obstacles, M = "
      "40\n\nAfter a 1 s warm-up of the same solve (the process is warm, as a replanning one "
      "is).\n\n",
      m.basis().size());
  header("solve");
  row("exact Hessian, 1 start", time_solve(base, &m, one));
  SolveOptions three;
  row("exact Hessian, 3 starts (the default)", time_solve(base, &m, three));
  SolveOptions limited = one;
  limited.hessian = Hessian::limited_memory;
  row("limited-memory Hessian, 1 start", time_solve(base, &m, limited));
  SolveOptions mumps = one;
  mumps.linear_solver = LinearSolver::mumps;
  row("exact Hessian, 1 start, MUMPS", time_solve(base, &m, mumps));
  SolveOptions unrefined = one;
  unrefined.max_refinements = 0;
  row("exact Hessian, 1 start, no refinement", time_solve(base, &m, unrefined));
  SolveOptions fd = one;
  fd.derivatives = Derivatives::finite_differences;
  row("forward differences (as BeBOT), 1 start", time_solve(base, &m, fd));

  std::printf(
      "\n### The penalty by the optimiser's rule and by the dense rule (adaptive Gauss-Kronrod), "
      "per pass of the refinement (the same problem, 1 start)\n\n");
  std::printf("| pass | panels | nodes | by its rule | dense | iterations |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|\n");
  const Summary refined = solve(base, &m, one);
  for (std::size_t pass = 0; pass < refined.refinements.size(); ++pass) {
    const Refinement& r = refined.refinements[pass];
    std::printf("| %zu | %d | %d | %.3g | %.3g | %d |\n", pass, r.panels, r.nodes,
                r.quadrature_penalty, r.dense_penalty, r.iterations);
  }

  std::printf("\n### Against the degree N (the same problem, M = max(40, 4N), 1 start)\n\n");
  header("N");
  for (int n : {5, 10, 15, 20, 25, 30, 40}) {
    Problem p = base;
    p.degree = n;
    p.quadrature_nodes = std::max(40, 4 * n);
    row(std::to_string(n) + ", exact", time_solve(p, &m, one));
    row(std::to_string(n) + ", limited-memory", time_solve(p, &m, limited));
  }

  std::printf("\n### Against the number of obstacles (degree 10, 1 start)\n\n");
  header("obstacles");
  for (int k = 0; k <= 8; ++k) {
    Problem p = base;
    p.obstacles.clear();
    for (int i = 0; i < k; ++i) {
      Obstacle o;
      o.center = Eigen::Vector2d(8.0 + 3.0 * (i % 2), -25.0 + 10.0 * i);
      o.radius_m = 1.0;
      p.obstacles.push_back(o);
    }
    row(std::to_string(k), time_solve(p, &m, one));
  }

  if (argc == 5) {
    const model::ArousalModel m2 = model::read_model(argv[3]);
    const Problem trees = read_problem(argv[4]);
    std::printf("\n### %s with %s (default starts)\n\n", argv[4], argv[3]);
    header("N");
    for (int n : {5, 10, 15, 20, 30, 40}) {
      Problem p = trees;
      p.degree = n;
      row(std::to_string(n) + ", exact", time_solve(p, &m2, SolveOptions{}));
    }
  }

  std::printf("\n### Rest to rest over 30 m, |v| <= 3, |a| <= 1 (1 start, no human)\n\n");
  header("N");
  for (int n : {5, 10, 15, 20, 25, 30, 40}) {
    Problem p = line(R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})", 30.0);
    p.degree = n;
    row(std::to_string(n) + ", exact", time_solve(p, nullptr, one));
    row(std::to_string(n) + ", exact, hulls of the whole curves (as BeBOT)",
        time_solve(p, nullptr, unrefined));
    row(std::to_string(n) + ", exact, MUMPS", time_solve(p, nullptr, mumps));
    row(std::to_string(n) + ", limited-memory", time_solve(p, nullptr, limited));
  }

  std::printf("\n### Convergence to analytic optima (rest to rest, t_f in s)\n\n");
  const double accel_only = 2.0 * std::sqrt(10.0), both = 30.0 / 3.0 + 3.0 / 1.0;
  const double r = 3.0, d = 10.0;
  const double detour = 2.0 * std::sqrt(d * d - r * r) + r * (M_PI - 2.0 * std::acos(r / d));
  std::printf(
      "| N | 10 m, a <= 1 (t* = %.4f) | 30 m, v <= 3, a <= 1 (t* = %.4f) | detour, v <= 1 (L/v = "
      "%.4f) |\n",
      accel_only, both, detour);
  std::printf("|---:|---:|---:|---:|\n");
  for (int n : {4, 6, 8, 10, 14, 20, 30}) {
    Problem a = line(R"({"max_acceleration_mps2": 1})", 10.0);
    Problem b = line(R"({"max_speed_mps": 3, "max_acceleration_mps2": 1})", 30.0);
    Problem c = problem_from_json(
        io::parse_json(R"({"start": {"position_m": [-10, 0]}, "goal": {"position_m": [10, 0]},
          "limits": {"max_speed_mps": 1},
          "obstacles": [{"shape": "circle", "center_m": [0, 0], "radius_m": 3}]})",
                       "detour"),
        "detour");
    a.degree = b.degree = c.degree = n;
    // max_refinements 0: the hulls of the whole velocity and acceleration curves bound them.
    const auto tf = [](const Problem& p, int starts, bool refine = true) {
      SolveOptions o;
      o.starts = starts;
      if (!refine) o.max_refinements = 0;
      const Summary res = solve(p, nullptr, o);
      return res.usable() ? res.best.trajectory.duration_s : NAN;
    };
    std::printf("| %d | %.4f | %.4f | %.4f |\n", n, tf(a, 1), tf(b, 1), tf(c, 3));
    if (n == 10) {
      std::printf("| 10, hulls of the whole curves | %.4f | %.4f | %.4f |\n", tf(a, 1, false),
                  tf(b, 1, false), tf(c, 3, false));
    }
  }
  return 0;
}
