// path-plan on random scenes it was never tuned on (plan/scenes.hpp), for `make bench`:
// per model and family the distribution of solve time and iterations and the failures, as
// Markdown on stdout; each failing scene is written to FAILURES_DIR to be run again with
// path-plan.
// Usage: saferoute_plan_family SCENES_2D SCENES_3D SEED FAILURES_DIR NAME=MODEL.json...
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "io/file.hpp"
#include "model/model_json.hpp"
#include "plan/scenes.hpp"
#include "plan/solver.hpp"
#include "plan/verify.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

struct Outcome {
  double ms = 0.0;
  int iterations = 0, most_iterations = 0;
  bool solved = false, hit_iteration_limit = false;
  double cost = 0.0;  // the best path's J
};

Outcome run(const Problem& p, const model::ArousalModel& m) {
  const auto began = std::chrono::steady_clock::now();
  const Summary s = solve(p, &m, SolveOptions{});
  Outcome o;
  o.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  o.iterations = s.ipopt_iterations;
  for (const Attempt& a : s.attempts) {
    o.most_iterations = std::max(o.most_iterations, a.iterations);
    o.hit_iteration_limit |= a.termination == Termination::iteration_limit ||
                             a.message.find("Maximum_Iterations") != std::string::npos;
  }
  o.solved = s.usable() && verify(*s.formulation, s.best.trajectory).limits_hold;
  o.cost = s.best.cost.total;
  return o;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(at);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr,
                 "usage: saferoute_plan_family SCENES_2D SCENES_3D SEED FAILURES_DIR "
                 "NAME=MODEL.json...\n");
    return 64;
  }
  const int counts[2] = {std::stoi(argv[1]), std::stoi(argv[2])};
  const auto seed = static_cast<std::uint64_t>(std::stoull(argv[3]));
  const std::string failures_dir = argv[4];
  std::printf(
      "| model | scenes | failures | iteration limit | median ms | p90 | p99 | max | "
      "iterations median | p90 | p99 | max | most in one solve |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int a = 5; a < argc; ++a) {
    const std::string spec = argv[a];
    const std::string name = spec.substr(0, spec.find('='));
    const model::ArousalModel m = model::read_model(spec.substr(spec.find('=') + 1));
    for (int dimension : {2, 3}) {
      SceneFamily family;
      family.dimension = dimension;
      family.seed = seed;
      std::vector<double> ms, iterations;
      int failures = 0, limits = 0, most = 0;
      for (int i = 0; i < counts[dimension - 2]; ++i) {
        const io::Json scene = random_scene(family, static_cast<std::uint64_t>(i));
        const Problem p = problem_from_json(scene, "scene");
        const Outcome o = run(p, m);
        ms.push_back(o.ms);
        iterations.push_back(o.iterations);
        most = std::max(most, o.most_iterations);
        limits += o.hit_iteration_limit;
        if (!o.solved) {
          ++failures;
          io::write_json(failures_dir + "/" + name + "-" + std::to_string(dimension) + "d-" +
                             std::to_string(i) + ".json",
                         scene);
        }
        std::fprintf(stderr, "%s %dd %d: %s %.1f ms %d iterations, J %.6g\n", name.c_str(),
                     dimension, i, o.solved ? "ok" : "FAILED", o.ms, o.iterations, o.cost);
      }
      if (ms.empty()) continue;
      std::printf(
          "| %s | %zu %d-D | %d | %d | %.1f | %.1f | %.1f | %.1f | %.0f | %.0f | %.0f | %.0f | %d "
          "|\n",
          name.c_str(), ms.size(), dimension, failures, limits, quantile(ms, 0.5),
          quantile(ms, 0.9), quantile(ms, 0.99), quantile(ms, 1.0), quantile(iterations, 0.5),
          quantile(iterations, 0.9), quantile(iterations, 0.99), quantile(iterations, 1.0), most);
    }
  }
  return 0;
}
