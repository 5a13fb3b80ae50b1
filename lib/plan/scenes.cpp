#include "plan/scenes.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <vector>

#include "random/random.hpp"

namespace saferoute::plan {
namespace {

// A walker is kept clear of the goal and of obstacles over this long (s): longer than any
// flight of the family (100 m at 3 m/s is 33 s).
constexpr double kWalkHorizon_s = 40.0;
constexpr int kPlacementTries = 200;

int uniform_int(Rng& rng, int low, int high) {  // [low, high]
  return low + static_cast<int>(rng.uniform() * (high - low + 1));
}

io::Json array(const Eigen::VectorXd& v) {
  io::Json a = io::Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

struct Person {
  Eigen::Vector2d head;      // horizontal, at t = 0
  Eigen::Vector2d velocity;  // m/s
  double height_m, clearance_m;
};

// The least horizontal distance from `point` to a person's head over the horizon.
double distance_to_walk(const Person& p, const Eigen::Vector2d& point) {
  const double speed2 = p.velocity.squaredNorm();
  double t = 0.0;
  if (speed2 > 0.0) t = std::clamp((point - p.head).dot(p.velocity) / speed2, 0.0, kWalkHorizon_s);
  return (p.head + t * p.velocity - point).norm();
}

// The chord's frame: a point `along` metres from the start and `lateral` to its left.
struct Chord {
  Eigen::Vector2d start, direction, normal;
  double length;
  Eigen::Vector2d at(double along, double lateral) const {
    return start + along * direction + lateral * normal;
  }
};

std::vector<Person> draw_people(Rng& rng, const Chord& chord, const Eigen::Vector2d& goal,
                                int count) {
  std::vector<Person> people;
  for (int tries = 0; static_cast<int>(people.size()) < count && tries < kPlacementTries; ++tries) {
    Person p;
    if (!people.empty() && rng.uniform() < 1.0 / 3.0) {
      const double angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
      p.head = people.back().head +
               rng.uniform(1.5, 4.0) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    } else {
      p.head = chord.at(rng.uniform(0.3, 0.7) * chord.length, rng.uniform(-6.0, 6.0));
    }
    p.height_m = rng.uniform() < 0.5 ? 1.2 : 1.7;
    p.clearance_m = rng.uniform(1.5, 3.0);
    p.velocity.setZero();
    if (rng.uniform() < 0.25) {
      const double angle = rng.uniform(0.0, 2.0 * std::numbers::pi);
      p.velocity = rng.uniform(0.5, 1.5) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    // Far enough from the start that a cruising robot can go round, never on the goal.
    if ((p.head - chord.start).norm() < 15.0 || distance_to_walk(p, goal) < p.clearance_m + 3.0)
      continue;
    people.push_back(p);
  }
  return people;
}

}  // namespace

io::Json random_scene(const SceneFamily& family, std::uint64_t index) {
  Rng rng(derive_seed(family.seed * 2 + static_cast<std::uint64_t>(family.dimension == 3), index));
  const bool three_d = family.dimension == 3;
  const double heading = rng.uniform(0.0, 2.0 * std::numbers::pi);
  Chord chord{Eigen::Vector2d::Zero(), {std::cos(heading), std::sin(heading)}, {}, 0.0};
  chord.normal = {-chord.direction.y(), chord.direction.x()};
  chord.length = rng.uniform(60.0, 100.0);
  const Eigen::Vector2d goal = chord.at(chord.length, 0.0);
  const double max_speed = rng.uniform(3.0, 8.0), max_acceleration = rng.uniform(1.0, 3.0);

  io::Json scene = {{"format", "saferoute-path-problem"},
                    {"format_version", 1},
                    {"description", "random scene " + std::to_string(index) + " of the " +
                                        (three_d ? "3-D" : "2-D") + " family of seed " +
                                        std::to_string(family.seed)},
                    {"dimension", family.dimension}};
  if (!three_d) scene["altitude_m"] = 1.6;
  const double start_z = rng.uniform(1.0, 5.0), goal_z = rng.uniform(1.0, 5.0);
  auto endpoint = [&](const Eigen::Vector2d& at, double z) {
    Eigen::VectorXd position(family.dimension), velocity = Eigen::VectorXd::Zero(family.dimension);
    position.head(2) = at;
    if (three_d) position(2) = z;
    if (rng.uniform() < 0.5) velocity.head(2) = rng.uniform(0.4, 0.8) * max_speed * chord.direction;
    return io::Json{{"position_m", array(position)}, {"velocity_mps", array(velocity)}};
  };
  scene["start"] = endpoint(chord.start, start_z);
  scene["goal"] = endpoint(goal, goal_z);
  scene["limits"] = {{"max_speed_mps", max_speed}, {"max_acceleration_mps2", max_acceleration}};

  const std::vector<Person> people =
      draw_people(rng, chord, goal, uniform_int(rng, 1, family.max_people));
  scene["humans"] = io::Json::array();
  for (const Person& p : people) {
    io::Json h = {{"head_position_m", {p.head.x(), p.head.y(), p.height_m}},
                  {"clearance_m", p.clearance_m},
                  {"facing_deg", rng.uniform(-180.0, 180.0)}};
    if (!p.velocity.isZero(0.0)) h["velocity_mps"] = {p.velocity.x(), p.velocity.y(), 0.0};
    scene["humans"].push_back(h);
  }

  scene["obstacles"] = io::Json::array();
  const int obstacles = uniform_int(rng, 0, family.max_obstacles);
  for (int placed = 0, tries = 0; placed < obstacles && tries < kPlacementTries; ++tries) {
    const Eigen::Vector2d centre =
        chord.at(rng.uniform(0.1, 0.9) * chord.length, rng.uniform(-15.0, 15.0));
    const double radius = rng.uniform(0.5, 3.0);
    const bool sphere = three_d && rng.uniform() < 0.5;
    bool clear =
        (centre - chord.start).norm() > radius + 10.0 && (centre - goal).norm() > radius + 10.0;
    for (const Person& p : people)
      clear = clear && distance_to_walk(p, centre) > radius + p.clearance_m + 0.5;
    if (!clear) continue;
    io::Json o = {{"radius_m", radius}};
    if (sphere) {
      o["shape"] = "sphere";
      o["center_m"] = {centre.x(), centre.y(), rng.uniform(1.0, 6.0)};
    } else {
      o["shape"] = three_d ? "cylinder" : "circle";
      o["center_m"] = {centre.x(), centre.y()};
    }
    scene["obstacles"].push_back(o);
    ++placed;
  }
  scene["penalty"] = {{"gamma", 10.0}, {"threshold", rng.uniform(1.0, 2.5)}};
  scene["polynomial"] = {{"degree", uniform_int(rng, family.min_degree, family.max_degree)}};
  return scene;
}

}  // namespace saferoute::plan
