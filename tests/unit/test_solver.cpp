// The solver's strategy round Ipopt: what every run costs, and what a converged run's
// point must meet.
#include <catch2/catch.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "plan/solver.hpp"
#include "plan/verify.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

Problem parse(const std::string& text) {
  return problem_from_json(io::parse_json(text, "p.json"), "p.json");
}

// A long flight past a thin pole, squeezed between it and a geofence just below it: the
// control points that carry the curve under the pole sit on the fence, where the pole's
// clearance rows change by thousands per unit of a (scaled) control point.
Problem fenced_pass(double fence_m) {
  return parse(R"({"start": {"position_m": [-100, 0]}, "goal": {"position_m": [100, 0]},
      "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 2},
      "polynomial": {"degree": 12},
      "region_m": {"min": [-102, )" +
               std::to_string(fence_m) + R"(], "max": [102, 10]},
      "obstacles": [{"shape": "circle", "center_m": [0, -0.05], "radius_m": 0.1}]})");
}

}  // namespace

TEST_CASE("a converged run meets its rows with control points on the geofence", "[plan][solver]") {
  // Ipopt relaxes variable bounds by 1e-8 and would project its last point back onto them
  // (a move that can break a clearance row whose derivative is large after convergence):
  // the bounds it is given are tightened by the relaxation instead, so its last point is
  // within them as it stands.
  for (double fence : {-0.25, -0.2}) {
    const Summary s = solve(fenced_pass(fence), nullptr, SolveOptions{});
    INFO("fence y >= " << fence << ": " << s.brief_report());
    REQUIRE(s.usable());
    for (const Attempt& a : s.attempts) {
      INFO("start " << a.start << ": " << a.message);
      CHECK(a.message.find("constraints not met") == std::string::npos);
    }
    const double lowest = s.best.trajectory.control_points.col(1).minCoeff();
    CHECK(lowest >= fence);
    CHECK(lowest < fence + 1e-3);  // on the fence: the case in point
    CHECK(verify(*s.formulation, s.best.trajectory).limits_hold);
  }
}

TEST_CASE("the summary's effort counts every Ipopt run, also those it drops", "[plan][solver]") {
  const Summary s = solve(fenced_pass(-0.25), nullptr, SolveOptions{});
  REQUIRE(s.usable());
  int iterations = 0;
  double seconds = 0.0;
  for (const Attempt& a : s.attempts) {
    iterations += a.iterations;
    seconds += a.solve_time_s;
  }
  CHECK(s.ipopt_iterations >= iterations);
  CHECK(s.solve_time_s >= seconds * (1.0 - 1e-12));
  CHECK(s.ipopt_iterations > 0);
}

TEST_CASE("solve options are validated, and solve() refuses any out of its range",
          "[plan][solver]") {
  std::string why = "unset";
  CHECK(SolveOptions{}.validate(&why));
  CHECK(why.empty());
  const std::vector<std::pair<std::function<void(SolveOptions&)>, std::string>> broken = {
      {[](SolveOptions& o) { o.starts = 0; }, "starts"},
      {[](SolveOptions& o) { o.max_iterations = 0; }, "max_iterations"},
      {[](SolveOptions& o) { o.max_refinements = -1; }, "max_refinements"},
      {[](SolveOptions& o) { o.hull_tolerance = 0.0; }, "hull_tolerance"},
      {[](SolveOptions& o) { o.hull_tolerance = 1.0; }, "hull_tolerance"},
      {[](SolveOptions& o) { o.continuation_degree = 2; }, "continuation_degree"},
      {[](SolveOptions& o) { o.tuning.constraint_margin = 1e-9; }, "constraint_margin"},
      {[](SolveOptions& o) { o.tuning.guess_time_factor = 0.9; }, "guess_time_factor"},
      {[](SolveOptions& o) { o.tuning.screening_ratio = 0.5; }, "screening_ratio"},
      {[](SolveOptions& o) { o.tuning.clearance_window = -1.0; }, "clearance_window"},
  };
  for (const auto& [spoil, name] : broken) {
    SolveOptions o;
    spoil(o);
    INFO(name);
    CHECK_FALSE(o.validate(&why));
    CHECK(why.find(name) != std::string::npos);
    CHECK_FALSE(o.validate());  // no message asked for
    CHECK_THROWS_WITH(solve(fenced_pass(-0.25), nullptr, o), Catch::Contains(name));
  }
}

TEST_CASE("past its deadline a solve starts no Ipopt run and says time_limit", "[plan][solver]") {
  SolveOptions o;
  o.deadline = std::chrono::steady_clock::now();  // already passed when the starts begin
  const Summary s = solve(fenced_pass(-0.25), nullptr, o);
  CHECK_FALSE(s.usable());
  CHECK(s.termination == Termination::time_limit);
  CHECK(s.ipopt_iterations == 0);
  CHECK(s.solve_time_s == 0.0);  // not even Ipopt's set-up
  REQUIRE_FALSE(s.attempts.empty());
  for (const Attempt& a : s.attempts) CHECK(a.termination == Termination::time_limit);
}
