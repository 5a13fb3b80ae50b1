#include <catch2/catch.hpp>
#include <cmath>

#include "plan/problem.hpp"
#include "plan/ranking.hpp"
#include "plan/solver.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

Problem parse(const std::string& text) {
  return problem_from_json(io::parse_json(text, "p.json"), "p.json");
}

// The sample problem's scene: past a seated person facing +x, at cruise speed.
const char* kIntersection = R"({
  "start": {"position_m": [3, 40], "velocity_mps": [0, -5]},
  "goal": {"position_m": [3, -40], "velocity_mps": [0, -5]},
  "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 1.5},
  "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 2}],
  "penalty": {"gamma": 10, "threshold": 1.5}})";

// The simulator's response in units of y (a study's typical offset and gain).
model::ArousalModel truth(features::TruthForm form = features::TruthForm::distance) {
  model::ArousalModel m;
  m.kind = model::ModelKind::simulator_response;
  m.degree = 0;
  m.response.shape.form = form;
  m.response.offset = 0.07;
  m.response.gain = 4.5;
  return m;
}

}  // namespace

TEST_CASE("rank correlations: known values, ties, reversal", "[ranking]") {
  const std::vector<double> a{1, 2, 3, 4, 5}, reversed{5, 4, 3, 2, 1};
  CHECK(kendall_tau(a, a) == 1.0);
  CHECK(spearman_rho(a, a) == Approx(1.0).epsilon(1e-15));
  CHECK(kendall_tau(a, reversed) == -1.0);
  CHECK(spearman_rho(a, reversed) == Approx(-1.0).epsilon(1e-15));
  // One swapped pair of five: tau = (9 - 1) / 10, rho = 1 - 6 * 2 / (5 * 24).
  const std::vector<double> swapped{1, 2, 4, 3, 5};
  CHECK(kendall_tau(a, swapped) == Approx(0.8).epsilon(1e-15));
  CHECK(spearman_rho(a, swapped) == Approx(0.9).epsilon(1e-15));
  // Monotone transforms do not change ranks; ties share their mean rank (tau-b).
  CHECK(kendall_tau(a, {1, 8, 27, 64, 125}) == 1.0);
  CHECK(kendall_tau({1, 1, 2, 3}, {1, 1, 2, 3}) == Approx(1.0).epsilon(1e-15));
  CHECK(spearman_rho({1, 1, 2, 3}, {2, 2, 5, 9}) == Approx(1.0).epsilon(1e-15));
  CHECK(std::isnan(kendall_tau({2, 2, 2}, {1, 2, 3})));
  CHECK(std::isnan(spearman_rho({1}, {1})));
}

TEST_CASE("the candidate family: seeded, from start to goal, spanning sides and distances",
          "[ranking]") {
  const Problem p = parse(kIntersection);
  const std::vector<Candidate> family = candidate_family(p, {});
  REQUIRE(family.size() == 48);
  const std::vector<Candidate> again = candidate_family(p, {});  // deterministic for the seed
  for (std::size_t i = 0; i < family.size(); ++i) {
    CHECK(again[i].trajectory.control_points == family[i].trajectory.control_points);
    CHECK(again[i].trajectory.duration_s == family[i].trajectory.duration_s);
  }
  CHECK(family.front().side.front() == 0);  // the straight line first
  int left = 0, right = 0;
  double nearest = INFINITY, farthest = 0.0;
  for (const Candidate& c : family) {
    const auto& q = c.trajectory.control_points;
    CHECK((q.row(0).transpose() - p.start.position).norm() < 1e-9);
    CHECK((q.row(q.rows() - 1).transpose() - p.goal.position).norm() < 1e-9);
    left += c.side.front() > 0;
    right += c.side.front() < 0;
    const double d = path_arousal(p, c.trajectory, truth(), {0.0}).min_distance_m;
    nearest = std::min(nearest, d);
    farthest = std::max(farthest, d);
  }
  CHECK(left >= 15);
  CHECK(right >= 15);
  CHECK(nearest < 4.0);
  CHECK(farthest > 12.0);
}

TEST_CASE(
    "ranking against the truth: the truth itself at 1, the same shape at another scale "
    "near it, the reversed response far below",
    "[ranking]") {
  // A reversal of the distance effect alone cannot rank below 0 on the peak: every path
  // passes through every distance from its closest one out to the start's, so the peak of
  // any function of distance alone does not grow with the closest distance, as the
  // truth's. Reversed here is the response's sign ("the closer, the calmer").
  const Problem p = parse(kIntersection);
  const model::ArousalModel t = truth();
  model::ArousalModel wider = t, reversed = t;
  wider.response.shape.distance_scale_m = 4.0;
  reversed.response.gain = -t.response.gain;
  const std::vector<Candidate> family = candidate_family(p, {});
  const RankingReport r =
      rank_models(p, family, {"truth", t}, {{"same", t}, {"wider", wider}, {"reversed", reversed}});
  REQUIRE(r.agreement.size() == 3);
  CHECK(r.agreement[0].tau_peak == Approx(1.0));
  CHECK(r.agreement[0].tau_excess == Approx(1.0));
  CHECK(r.agreement[0].rho_excess == Approx(1.0));
  CHECK(r.agreement[1].rho_peak > 0.95);
  CHECK(r.agreement[1].rho_excess > 0.9);
  // Its peak is the start's state (0.27 measured).
  CHECK(r.agreement[2].tau_peak < 0.3);
  // The same figures on any number of threads.
  const RankingReport one =
      rank_models(p, family, {"truth", t}, {{"same", t}, {"wider", wider}}, 1);
  CHECK(one.agreement[1].tau_excess == r.agreement[1].tau_excess);
}

TEST_CASE(
    "under the direction form, a pass behind the gaze is the stronger, and the oracle "
    "takes the side in view",
    "[ranking][truth]") {
  // A flight along y through the head of a person facing +x: the two ways round are the
  // same length, one in view (x > 0), one behind (x < 0).
  const Problem p = parse(R"({
    "start": {"position_m": [0, 30], "velocity_mps": [0, -4]},
    "goal": {"position_m": [0, -30], "velocity_mps": [0, -4]},
    "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 2},
    "humans": [{"head_position_m": [0, 0, 1.2], "clearance_m": 3, "facing_deg": 0}],
    "penalty": {"gamma": 10, "threshold": 0.3}})");
  const model::ArousalModel direction = truth(features::TruthForm::direction);
  // Each candidate and its mirror image across the line of flight: the peak behind is up to
  // out_of_view_factor (1.5) times the peak in front, never more (the view factor is 1 to
  // 1.5 everywhere), and near it (the peak comes just before the closest point, where the
  // bearing is near +-1 but not at it).
  const std::vector<Candidate> family = candidate_family(p, {.paths = 12});
  for (const Candidate& c : family) {
    if (c.side.front() == 0) continue;
    Trajectory mirror = c.trajectory;
    mirror.control_points.col(0) *= -1.0;
    const double own = path_arousal(p, c.trajectory, direction, {0.0}).peak,
                 other = path_arousal(p, mirror, direction, {0.0}).peak;
    const bool behind = c.trajectory.control_points.col(0).mean() < 0.0;
    const double ratio = behind ? own / other : other / own;
    CHECK(ratio > 1.4);
    CHECK(ratio <= 1.5 + 1e-9);
  }
  SolveOptions options;
  options.starts = 4;
  const Summary r = solve(p, &direction, options);
  INFO(r.brief_report());
  REQUIRE(r.usable());
  const Trajectory& oracle = r.best.trajectory;
  CHECK(oracle.control_points.col(0).mean() > 1.0);  // in view
  // Its mirror image behind the person would cost more (same time, higher penalty).
  Trajectory behind = oracle;
  behind.control_points.col(0) *= -1.0;
  const double ahead_excess = path_arousal(p, oracle, direction, {0.3}).excess,
               behind_excess = path_arousal(p, behind, direction, {0.3}).excess;
  CHECK(behind_excess > 1.3 * ahead_excess);
}
