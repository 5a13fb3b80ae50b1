#include <catch2/catch.hpp>
#include <cmath>
#include <deque>

#include "model/model_json.hpp"
#include "plan/corridor.hpp"
#include "plan/problem.hpp"
#include "plan/scenes.hpp"
#include "plan/solver.hpp"
#include "plan/verify.hpp"

using namespace saferoute;
using namespace saferoute::plan;

namespace {

Problem parse(const std::string& text) {
  return problem_from_json(io::parse_json(text, "p.json"), "p.json");
}

double distance_to_polyline(const std::vector<Eigen::Vector2d>& way, const Eigen::Vector2d& c) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < way.size(); ++i) {
    const Eigen::Vector2d ab = way[i + 1] - way[i];
    const double s = std::clamp((c - way[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (way[i] + s * ab - c).norm());
  }
  return best;
}

// An independent check of a corridor's existence: a flood fill of a 5 cm grid over the
// region, a cell free when its centre is outside every obstacle.
bool grid_connects(const Problem& p) {
  constexpr double kCell = 0.05;
  const Eigen::Vector2d low = p.region.min.head(2), high = p.region.max.head(2);
  const int nx = static_cast<int>((high.x() - low.x()) / kCell),
            ny = static_cast<int>((high.y() - low.y()) / kCell);
  auto centre = [&](int i, int j) {
    return Eigen::Vector2d(low.x() + (i + 0.5) * kCell, low.y() + (j + 0.5) * kCell);
  };
  auto free = [&](int i, int j) {
    for (const Obstacle& o : p.obstacles)
      if ((centre(i, j) - o.center.head(2)).norm() < o.radius_m) return false;
    return true;
  };
  auto cell_of = [&](const Eigen::VectorXd& x) {
    return std::pair<int, int>{static_cast<int>((x(0) - low.x()) / kCell),
                               static_cast<int>((x(1) - low.y()) / kCell)};
  };
  std::vector<char> seen(static_cast<std::size_t>(nx * ny), 0);
  std::deque<std::pair<int, int>> queue{cell_of(p.start.position)};
  const auto goal = cell_of(p.goal.position);
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    if (i < 0 || j < 0 || i >= nx || j >= ny || seen[static_cast<std::size_t>(i * ny + j)] ||
        !free(i, j))
      continue;
    if (std::pair{i, j} == goal) return true;
    seen[static_cast<std::size_t>(i * ny + j)] = 1;
    queue.insert(queue.end(), {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}});
  }
  return false;
}

// Four trees of radius 3 m across a region 20 m wide, each touching the next but for a gap
// of `gap_m` (negative: an overlap) between the second and the third; the outer two meet
// the region's edges.
std::string fence(double gap_m) {
  const double third = 3.0 + gap_m;  // the second tree's top is at y = 0
  return R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [40, 0]},
    "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 2},
    "region_m": {"min": [-5, -10], "max": [45, 10]},
    "obstacles": [{"shape": "circle", "center_m": [20, -8], "radius_m": 3},
                  {"shape": "circle", "center_m": [20, -3], "radius_m": 3},
                  {"shape": "circle", "center_m": [20, )" +
         std::to_string(third) + R"(], "radius_m": 3},
                  {"shape": "circle", "center_m": [20, )" +
         std::to_string(third + 5.0) + R"(], "radius_m": 3}]})";
}

}  // namespace

TEST_CASE("corridors: a free line is the first way, a tree on it is passed on either side",
          "[corridor]") {
  const Problem free = parse(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [60, 0]},
    "limits": {"max_speed_mps": 5}, "humans": [{"head_position_m": [30, 20, 1.2], "clearance_m": 2}]})");
  const CorridorSearch a = find_corridors(free);
  REQUIRE_FALSE(a.blocked);
  REQUIRE(!a.ways.empty());
  CHECK(a.ways.front().waypoints.size() == 2);
  CHECK(a.ways.front().length_m == Approx(60.0));

  const Problem tree = parse(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [60, 0]},
    "limits": {"max_speed_mps": 5}, "obstacles": [{"shape": "circle", "center_m": [30, 0.5], "radius_m": 3}]})");
  const CorridorSearch b = find_corridors(tree);
  REQUIRE(b.ways.size() >= 2);
  CHECK(b.ways[0].sides[0] == -1);  // the shorter way: below the centre, 0.5 m above the line
  CHECK(b.ways[1].sides[0] == 1);
  CHECK(b.ways[0].length_m < b.ways[1].length_m);
  const double grown = 3.0 * CorridorOptions{}.inflation + CorridorOptions{}.margin_m;
  for (const Way& w : b.ways) CHECK(distance_to_polyline(w.waypoints, {30, 0.5}) >= grown - 1e-9);
}

TEST_CASE("corridors: a group whose clearances overlap is gone round, never through",
          "[corridor]") {
  // Three people 3 m apart with clearances of 2.5 m: the gaps between them are closed.
  const Problem group = parse(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [80, 0]},
    "limits": {"max_speed_mps": 5},
    "humans": [{"head_position_m": [40, -3, 1.6], "clearance_m": 2.5},
               {"head_position_m": [40, 0, 1.6], "clearance_m": 2.5},
               {"head_position_m": [40, 3, 1.6], "clearance_m": 2.5}]})");
  const CorridorSearch c = find_corridors(group);
  REQUIRE(c.ways.size() >= 2);
  for (const Way& w : c.ways) {
    // Every person on the same side: the way passes the group as one.
    CHECK(std::abs(w.sides[0] + w.sides[1] + w.sides[2]) == 3);
    for (const Human& h : group.humans)
      CHECK(distance_to_polyline(w.waypoints, h.head_m.head(2)) > h.clearance_m);
  }
  CHECK(c.ways[0].sides[0] != c.ways[1].sides[0]);
}

TEST_CASE("corridors: a fence across the region has no corridor, a gap of 30 cm has one",
          "[corridor]") {
  const Problem closed = parse(fence(-0.5));
  const CorridorSearch none = find_corridors(closed);
  CHECK(none.blocked);
  CHECK_FALSE(grid_connects(closed));  // the independent check agrees
  CHECK_THAT(none.reason, Catch::Contains("obstacle 2") && Catch::Contains("obstacle 3"));

  const Problem open = parse(fence(0.3));
  CHECK(grid_connects(open));
  const CorridorSearch one = find_corridors(open);
  REQUIRE_FALSE(one.blocked);
  REQUIRE(one.ways.size() == 1);  // through the gap, which the grown discs close
  CHECK(distance_to_polyline(one.ways[0].waypoints, {20, -3}) >= 3.0 - 1e-9);

  // The solver says so without a solve.
  const Summary s = solve(closed, nullptr, {});
  CHECK(s.termination == Termination::no_corridor);
  CHECK(s.attempts.empty());
}

TEST_CASE("a curve along a way keeps the boundary states and the limits, and clears the tree",
          "[corridor]") {
  const Problem p = parse(R"({"start": {"position_m": [0, 0], "velocity_mps": [4, 0]},
    "goal": {"position_m": [60, 0]}, "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 1.5},
    "obstacles": [{"shape": "circle", "center_m": [30, 0], "radius_m": 3}],
    "polynomial": {"degree": 12}})");
  const CorridorSearch c = find_corridors(p);
  REQUIRE(c.ways.size() >= 2);
  for (const Way& w : c.ways) {
    const Trajectory t = curve_along(p, w, 1.02);
    REQUIRE(t.degree() == 12);
    CHECK((t.control_points.row(0).transpose() - p.start.position).norm() < 1e-12);
    CHECK((t.control_points.row(12).transpose() - p.goal.position).norm() < 1e-12);
    const bernstein::Points v = t.velocity_points(), a = t.acceleration_points();
    CHECK((v.row(0).transpose() - p.start.velocity).norm() < 1e-9);
    CHECK(v.row(v.rows() - 1).norm() < 1e-9);
    CHECK(v.rowwise().squaredNorm().maxCoeff() <= 25.0 + 1e-9);
    CHECK(a.rowwise().squaredNorm().maxCoeff() <= 2.25 + 1e-9);
    double nearest = INFINITY;
    for (const State& s : sample_uniformly(t, 2001))
      nearest = std::min(nearest, (s.position - Eigen::Vector2d(30, 0)).norm());
    // A guess, not a guarantee: it cuts the polygon's corners by up to a few percent of the
    // way (the NLP's clearance rows make the clearance exact).
    CHECK(nearest > 2.5);
  }
}

TEST_CASE("a curve along a way meets an acceleration limit below 1 m/s^2 too", "[corridor]") {
  // The ratio to the limit, not to its square root: a_max = 0.4 allows 0.4, not 0.63.
  const Problem p = parse(R"({"start": {"position_m": [0, 0]}, "goal": {"position_m": [60, 0]},
    "limits": {"max_speed_mps": 5, "max_acceleration_mps2": 0.4},
    "obstacles": [{"shape": "circle", "center_m": [30, 0], "radius_m": 3}],
    "polynomial": {"degree": 10}})");
  for (const Way& w : find_corridors(p).ways) {
    const Trajectory t = curve_along(p, w, 1.0);
    CHECK(t.acceleration_points().rowwise().squaredNorm().maxCoeff() <= 0.16 * (1 + 1e-9));
    CHECK(t.velocity_points().rowwise().squaredNorm().maxCoeff() <= 25.0 * (1 + 1e-9));
  }
}

TEST_CASE("random scenes: the same document for the same seed and index, every one valid",
          "[corridor][scenes]") {
  for (int dimension : {2, 3}) {
    SceneFamily family;
    family.dimension = dimension;
    CHECK(random_scene(family, 7) == random_scene(family, 7));
    CHECK(random_scene(family, 7) != random_scene(family, 8));
    for (std::uint64_t i = 0; i < 200; ++i) {
      const Problem p = problem_from_json(random_scene(family, i), "scene");  // no throw
      CHECK(p.dimension == dimension);
      CHECK(p.humans.size() >= 1);
      CHECK(p.humans.size() <= 5);
      CHECK(p.obstacles.size() <= 8);
      CHECK(p.degree >= 8);
      CHECK(p.degree <= 16);
      const double chord = (p.goal.position - p.start.position).head(2).norm();
      CHECK(chord >= 60.0);
      CHECK(chord <= 100.0);
    }
  }
}

TEST_CASE("a reduced family of random scenes: every one planned and verified",
          "[corridor][family]") {
  // make bench runs 500 and 200 of them with the truth and an HMM (docs/performance.md).
  const model::ArousalModel truth =
      model::read_model(std::string(SAFEROUTE_SOURCE_DIR) + "/sample_data/study/truth-model.json");
  for (int dimension : {2, 3}) {
    SceneFamily family;
    family.dimension = dimension;
    family.seed = 20261225;
    for (std::uint64_t i = 0; i < (dimension == 2 ? 8u : 4u); ++i) {
      const Problem p = problem_from_json(random_scene(family, i), "scene");
      const Summary s = solve(p, &truth, {});
      INFO("dimension " << dimension << ", scene " << i << ": " << s.message);
      REQUIRE(s.usable());
      CHECK(verify(*s.formulation, s.best.trajectory).limits_hold);
    }
  }
}
