#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "plan/score.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

// f = 1 + 0.1 x_m: a degree-1 model on one feature (identity standardisation).
model::ArousalModel linear_in_x() {
  model::ArousalModel m;
  m.kind = model::ModelKind::gaussian;
  m.degree = 1;
  m.standardisation.mean.fill(0.0);
  m.standardisation.sd.fill(1.0);
  const model::PolynomialBasis basis = m.basis();
  m.parameters.beta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(basis.size()));
  for (std::size_t j = 0; j < basis.size(); ++j) {
    const std::vector<int>& e = basis.exponents()[j];
    int order = 0;
    for (int power : e) order += power;
    if (order == 0) m.parameters.beta(static_cast<Eigen::Index>(j)) = 1.0;
    if (order == 1 && e[features::kX] == 1) m.parameters.beta(static_cast<Eigen::Index>(j)) = 0.1;
  }
  return m;
}

// From (-10, 3) to (10, 3) in 4 s, degree 5, equally spaced control points: 5 m/s.
Trajectory straight_line() {
  const int n = 5;
  Trajectory t{bernstein::Points(n + 1, 2), 4.0};
  for (int k = 0; k <= n; ++k) t.control_points.row(k) << -10.0 + 20.0 * k / n, 3.0;
  return t;
}

}  // namespace

TEST_CASE("path scores equal their analytic values on a straight line", "[plan][score]") {
  // From (-10, 3) to (10, 3) at 5 m/s (equally spaced control points: a constant
  // velocity) at 1.6 m, past a head at (0, 0, 1.2): f(t) = 0.5 + 0.5 t over t_f = 4 s.
  const Problem p = problem_from_json(
      io::parse_json(R"({"start": {"position_m": [-10, 3]}, "goal": {"position_m": [10, 3]},
        "altitude_m": 1.6, "limits": {"max_speed_mps": 6}, "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 1}]})",
                     "p.json"),
      "p.json");
  const Trajectory t = straight_line();
  const model::ArousalModel m = linear_in_x();
  const PathScore s = score_path(p, t, m, {1.0, 2.0, 1.5});
  REQUIRE(s.humans.size() == 1);
  CHECK(s.duration_s == 4.0);
  CHECK(s.humans[0].min_distance_m == Approx(std::sqrt(9.0 + 0.16)).epsilon(1e-9));
  CHECK(s.humans[0].arousal_integral == Approx(4.0).epsilon(1e-10));  // mean 1 over 4 s
  CHECK(s.humans[0].arousal_peak == Approx(2.0).epsilon(1e-12));
  CHECK(s.humans[0].time_above_s == Approx(1.0).epsilon(1e-9));  // x > 5 m: t > 3 s
  // gamma * integral over t > 2 of (0.5 (t - 2))^2 = 2 * 0.25 * 8 / 3.
  CHECK(s.penalty == Approx(4.0 / 3.0).epsilon(1e-8));
  CHECK(s.cost == Approx(4.0 + 4.0 / 3.0).epsilon(1e-8));
  // No penalty without gamma; a level above the peak is never reached.
  const PathScore quiet = score_path(p, t, m, {1.0, 0.0, 2.5});
  CHECK(quiet.penalty == 0.0);
  CHECK(quiet.humans[0].time_above_s == 0.0);
  // The CSV: one row per path and model, the person's columns suffixed.
  const std::string csv =
      scores_csv(p, {{"line", t, {}}, {"again", t, {}}}, {{"linear", &m}}, {1.0, 2.0, 1.5});
  CHECK(csv.rfind("path,model,duration_s,threshold,gamma,penalty,cost,above,min_distance_h1_m,"
                  "arousal_integral_h1,arousal_peak_h1,time_above_h1_s\nline,linear,4,1,2,",
                  0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);
}

TEST_CASE("a flight's scores on its samples equal the path's on dense rules", "[plan][score]") {
  const Problem p = problem_from_json(
      io::parse_json(R"({"start": {"position_m": [-10, 3]}, "goal": {"position_m": [10, 3]},
        "altitude_m": 1.6, "limits": {"max_speed_mps": 6},
        "humans": [{"head_position_m": [0, 0, 1.2], "velocity_mps": [1, 0.5, 0]}]})",
                     "p.json"),
      "p.json");
  const Trajectory t = straight_line();
  const model::ArousalModel m = linear_in_x();
  std::vector<FlightSample> flight;
  const StateEvaluator states(t);
  for (int i = 0; i <= 4000; ++i) {
    const State x = states.at(i / 4000.0);
    flight.push_back(
        {x.t_s + 100.0, to_world(p, x.position, false), to_world(p, x.velocity, true)});
  }
  const ScoreSettings settings{0.2, 2.0, 0.4};
  const PathScore path = score_path(p, t, m, settings);
  const PathScore flown = score_flight(p, flight, m, settings);  // times from 100 s: relative
  CHECK(flown.duration_s == Approx(path.duration_s).epsilon(1e-12));
  // The person walks: f = 1 + 0.1 (x - x_head(t)); trapezoid and samples against the exact.
  CHECK(flown.humans[0].min_distance_m == Approx(path.humans[0].min_distance_m).epsilon(1e-6));
  CHECK(flown.humans[0].arousal_integral == Approx(path.humans[0].arousal_integral).epsilon(1e-9));
  CHECK(flown.humans[0].arousal_peak == Approx(path.humans[0].arousal_peak).epsilon(1e-9));
  CHECK(flown.humans[0].time_above_s == Approx(path.humans[0].time_above_s).epsilon(1e-6));
  CHECK(flown.penalty == Approx(path.penalty).epsilon(1e-6));
}
