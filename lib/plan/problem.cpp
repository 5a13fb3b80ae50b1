#include "plan/problem.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bernstein/bernstein.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "model/model_json.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {
namespace {

using io::Json;

Eigen::VectorXd vector_of(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

struct ProblemReader : io::JsonReader {
  Eigen::VectorXd point(const Json& object, const std::string& key, const std::string& pointer,
                        int size, const io::Range& range = io::range::position) const {
    return vector_of(numbers(member(object, key, pointer), pointer + "/" + key,
                             static_cast<std::size_t>(size), range));
  }

  Endpoint endpoint(const Json& object, const std::string& pointer, int dimension) const {
    only_members(object, {"position_m", "velocity_mps"}, pointer);
    Endpoint e{point(object, "position_m", pointer, dimension), Eigen::VectorXd::Zero(dimension)};
    if (object.contains("velocity_mps"))
      e.velocity = point(object, "velocity_mps", pointer, dimension, io::range::velocity);
    return e;
  }

  std::optional<double> optional_limit(const Json& object, const std::string& key,
                                       const io::Range& range) const {
    if (!object.contains(key) || object[key].is_null()) return std::nullopt;
    return number(object[key], "/limits/" + key, range);
  }

  Obstacle obstacle(const Json& object, const std::string& pointer, int dimension) const {
    only_members(object, {"shape", "center_m", "radius_m"}, pointer);
    const Json& shape = member(object, "shape", pointer);
    Obstacle o;
    if (dimension == 2 && shape == "circle") {
      o.shape = Shape::circle;
    } else if (dimension == 3 && shape == "sphere") {
      o.shape = Shape::sphere;
    } else if (dimension == 3 && shape == "cylinder") {
      o.shape = Shape::cylinder;
    } else {
      fail(pointer + "/shape", dimension == 2 ? "must be \"circle\" in a 2-D problem"
                                              : "must be \"sphere\" or \"cylinder\" in 3-D");
    }
    o.center = point(object, "center_m", pointer, o.shape == Shape::sphere ? 3 : 2);
    o.radius_m =
        positive(member(object, "radius_m", pointer), pointer + "/radius_m", io::range::length);
    return o;
  }

  Human human(const Json& object, const std::string& pointer) const {
    only_members(object,
                 {"head_position_m", "clearance_m", "velocity_mps", "track", "waypoints",
                  "track_degree", "facing_deg"},
                 pointer);
    if (object.contains("head_position_m") + object.contains("track") +
            object.contains("waypoints") !=
        1)
      fail(pointer, "needs exactly one of head_position_m, track and waypoints");
    Human h;
    if (object.contains("clearance_m")) {
      h.clearance_m = number(object["clearance_m"], pointer + "/clearance_m", io::range::length);
    }
    if (object.contains("track_degree") && !object.contains("waypoints"))
      fail(pointer + "/track_degree", "applies to waypoints only");
    if (object.contains("head_position_m")) {
      h.head_m = point(object, "head_position_m", pointer, 3);
      if (object.contains("velocity_mps"))
        h.velocity_mps = point(object, "velocity_mps", pointer, 3, io::range::velocity);
      if (h.velocity_mps.head<2>().norm() > 0.0)  // a walker looks where they walk
        h.yaw_rad = std::atan2(h.velocity_mps.y(), h.velocity_mps.x());
      facing(object, pointer, h);
      return h;
    }
    if (object.contains("velocity_mps"))
      fail(pointer + "/velocity_mps", "goes with head_position_m only: a track is the motion");
    if (object.contains("track")) {
      h.track = std::make_shared<const HeadTrack>(track(object["track"], pointer + "/track"));
    } else {
      const int degree =
          object.contains("track_degree")
              ? integer(object["track_degree"], pointer + "/track_degree", 1, kMaxTrackDegree)
              : kDefaultTrackDegree;
      FittedTrack fit = waypoints(object["waypoints"], pointer + "/waypoints", degree);
      h.track = std::make_shared<const HeadTrack>(std::move(fit.track));
      h.track_deviation_m = fit.deviation_m;
      // The guarantee is for the walk, not only the fit.
      if (h.clearance_m > 0.0) h.clearance_m += fit.deviation_m;
    }
    h.head_m = h.track->position(0.0);
    const Eigen::Vector3d walk = h.track->derivative(1, 0.0);
    if (walk.head<2>().norm() > 0.0) h.yaw_rad = std::atan2(walk.y(), walk.x());
    facing(object, pointer, h);
    return h;
  }

  // facing_deg, where given, counter-clockwise from +x (else a walker faces the way they
  // walk at the start, and one who stands faces +x).
  void facing(const Json& object, const std::string& pointer, Human& h) const {
    if (object.contains("facing_deg")) {
      h.yaw_rad = number(object["facing_deg"], pointer + "/facing_deg", io::range::angle) *
                  std::numbers::pi / 180.0;
    }
  }

  HeadTrack track(const Json& object, const std::string& pointer) const {
    only_members(object, {"control_points_m", "duration_s"}, pointer);
    const double duration =
        positive(member(object, "duration_s", pointer), pointer + "/duration_s", io::range::time);
    const Json& rows = member(object, "control_points_m", pointer);
    if (!rows.is_array() || rows.size() < 2 || rows.size() > kMaxTrackDegree + 1)
      fail(pointer + "/control_points_m",
           "must list 2 to " + std::to_string(kMaxTrackDegree + 1) + " control points");
    Eigen::MatrixXd points(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t k = 0; k < rows.size(); ++k)
      points.row(static_cast<Eigen::Index>(k)) =
          vector_of(numbers(rows[k], pointer + "/control_points_m/" + std::to_string(k), 3,
                            io::range::position))
              .transpose();
    return HeadTrack(std::move(points), duration);
  }

  FittedTrack waypoints(const Json& list, const std::string& pointer, int degree) const {
    if (!list.is_array() || list.size() < 2) fail(pointer, "must list at least 2 waypoints");
    std::vector<double> times;
    Eigen::MatrixXd positions(static_cast<Eigen::Index>(list.size()), 3);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string at = pointer + "/" + std::to_string(k);
      only_members(list[k], {"t_s", "position_m"}, at);
      times.push_back(number(member(list[k], "t_s", at), at + "/t_s", io::range::time));
      if (k == 0 && times[0] != 0.0) fail(at + "/t_s", "must be 0: the flight's start");
      if (k > 0 && !(times[k] > times[k - 1])) fail(at + "/t_s", "must be after the one before");
      positions.row(static_cast<Eigen::Index>(k)) = point(list[k], "position_m", at, 3).transpose();
    }
    return fit_waypoints(times, positions, degree);
  }

  // control_points_m and duration_s of `object`; any degree from 3 to `max_degree`.
  InitialGuess guess(const Json& object, const std::string& pointer, int max_degree,
                     int dimension) const {
    const Json& rows = member(object, "control_points_m", pointer);
    if (!rows.is_array() || rows.size() < 4 || static_cast<int>(rows.size()) > max_degree + 1)
      fail(pointer + "/control_points_m", "must list 4 to degree + 1 control points");
    const int degree = static_cast<int>(rows.size()) - 1;
    InitialGuess g{Eigen::MatrixXd(degree + 1, dimension), 0.0};
    for (int k = 0; k <= degree; ++k) {
      g.control_points.row(k) =
          vector_of(numbers(rows[static_cast<std::size_t>(k)],
                            pointer + "/control_points_m/" + std::to_string(k),
                            static_cast<std::size_t>(dimension), io::range::position))
              .transpose();
    }
    g.duration_s = positive(member(object, "duration_s", pointer), pointer + "/duration_s",
                            io::range::duration);
    return g;
  }

  Region region(const Json& object, int dimension) const {
    only_members(object, {"min", "max"}, "/region_m");
    Region r{point(object, "min", "/region_m", dimension),
             point(object, "max", "/region_m", dimension)};
    if (!(r.min.array() < r.max.array()).all()) fail("/region_m", "needs min < max on every axis");
    return r;
  }

  void read_limits(const Json& object, Problem& p) const {
    only_members(object, {"max_speed_mps", "max_acceleration_mps2"}, "/limits");
    p.max_speed_mps = optional_limit(object, "max_speed_mps", io::range::speed_limit);
    p.max_acceleration_mps2 =
        optional_limit(object, "max_acceleration_mps2", io::range::acceleration_limit);
    if (!p.max_speed_mps && !p.max_acceleration_mps2)
      fail("/limits", "needs max_speed_mps or max_acceleration_mps2 (else the minimum time is 0)");
  }

  void read_penalty(const Json& object, Problem& p) const {
    only_members(object, {"gamma", "threshold", "max_arousal"}, "/penalty");
    if (object.contains("gamma")) {
      p.gamma = number(object["gamma"], "/penalty/gamma", io::range::penalty_weight);
    }
    if (object.contains("threshold"))
      p.threshold = number(object["threshold"], "/penalty/threshold", io::range::target);
    if (object.contains("max_arousal"))
      p.max_arousal = number(object["max_arousal"], "/penalty/max_arousal", io::range::target);
  }

  void read_polynomial(const Json& object, Problem& p) const {
    only_members(object, {"degree", "quadrature_nodes", "clearance_pieces", "derivative_pieces"},
                 "/polynomial");
    // Degree 3 is the least with the four boundary conditions on separate control points.
    if (object.contains("degree"))
      p.degree = integer(object["degree"], "/polynomial/degree", 3, kMaxDegree);
    if (object.contains("quadrature_nodes"))
      p.quadrature_nodes =
          integer(object["quadrature_nodes"], "/polynomial/quadrature_nodes", 2, 1000);
    if (object.contains("clearance_pieces"))
      p.clearance_pieces =
          integer(object["clearance_pieces"], "/polynomial/clearance_pieces", 1, 64);
    if (object.contains("derivative_pieces"))
      p.derivative_pieces =
          integer(object["derivative_pieces"], "/polynomial/derivative_pieces", 1, 64);
  }
};

// Each endpoint inside the region, outside every keep-out zone, and no faster than the
// speed limit (its velocity is a velocity control point of the curve).
void check_endpoints(const Problem& p, const ProblemReader& r) {
  const std::vector<KeepOut> zones = keep_outs(p);
  for (const auto& [name, e] : {std::pair{"start", &p.start}, std::pair{"goal", &p.goal}}) {
    if ((e->position.array() < p.region.min.array()).any() ||
        (e->position.array() > p.region.max.array()).any()) {
      r.fail(std::string("/") + name + "/position_m", "is outside the region");
    }
    for (const KeepOut& k : zones) {
      // Where a walking person will be when the goal is reached depends on t_f: the
      // clearance rows keep the curve away from them; the start is checked at t = 0.
      if (k.moves() && e == &p.goal) continue;
      const double d = std::sqrt(squared_distance(k, e->position));
      if (d <= k.radius_m) {
        io::fail_data(std::string("the ") + name + " is inside " + k.name + " (" +
                          io::format_general(d, 4) + " m from it, keep-out radius " +
                          io::format_general(k.radius_m, 4) + " m)",
                      {r.source});
      }
    }
    if (p.max_speed_mps && e->velocity.norm() > *p.max_speed_mps)
      r.fail(std::string("/") + name + "/velocity_mps", "is faster than /limits/max_speed_mps");
  }
}

// No person's head inside an obstacle at the start of the flight (a misplaced coordinate:
// no flight can keep that person's clearance and the obstacle's at once).
void check_people_outside_obstacles(const Problem& p, const ProblemReader& r) {
  for (std::size_t i = 0; i < p.humans.size(); ++i) {
    const Eigen::Vector3d head = p.humans[i].head_m;
    for (std::size_t j = 0; j < p.obstacles.size(); ++j) {
      const Obstacle& o = p.obstacles[j];
      const double d = o.shape == Shape::sphere ? (head - o.center).norm()
                                                : (head.head(2) - o.center.head(2)).norm();
      if (d < o.radius_m) {
        r.fail("/humans/" + std::to_string(i),
               "has the head inside obstacle " + std::to_string(j + 1) + " (" +
                   io::format_general(d, 4) + " m from its centre, radius " +
                   io::format_general(o.radius_m, 4) + " m)");
      }
    }
  }
}

// A tracked person's head is known until the track ends; a flight that cannot end by then
// (the distance at the speed limit: a lower bound of any flight's time) has no plan.
void check_tracks(const Problem& p, const ProblemReader& r) {
  if (!p.max_speed_mps) return;
  const double quickest = (p.goal.position - p.start.position).norm() / *p.max_speed_mps;
  for (std::size_t i = 0; i < p.humans.size(); ++i) {
    const Human& h = p.humans[i];
    if (h.track && h.track->duration_s() < quickest)
      io::fail_data("human " + std::to_string(i + 1) + "'s track ends at " +
                        io::format_general(h.track->duration_s(), 4) +
                        " s, before the quickest flight to the goal could (" +
                        io::format_general(quickest, 4) + " s)",
                    {r.source});
  }
}

}  // namespace

InitialGuess elevated(const InitialGuess& guess, int degree) {
  return {bernstein::elevated(guess.control_points, degree), guess.duration_s};
}

Human Human::after(double t_s) const {
  Human h = *this;
  h.head_m = head_at(t_s);
  if (track) {
    h.track =
        t_s < track->duration_s() ? std::make_shared<const HeadTrack>(track->after(t_s)) : nullptr;
  }
  return h;
}

Human Human::observed(const Eigen::Vector3d& head, const Eigen::Vector3d& velocity) const {
  Human h = *this;
  h.head_m = head;
  h.velocity_mps = velocity;
  h.track = nullptr;
  if (h.clearance_m > 0.0) h.clearance_m -= track_deviation_m;  // no fit any more
  h.track_deviation_m = 0.0;
  return h;
}

Eigen::VectorXd KeepOut::center_at(double t_s) const {
  if (track) return track->position(t_s)(axes);
  return moves() ? Eigen::VectorXd(center + velocity * t_s) : center;
}

HeadTrack::FlightCoefficients KeepOut::over_flight(double tf, int degree) const {
  const auto axis_count = static_cast<Eigen::Index>(axes.size());
  if (track) {
    const HeadTrack::FlightCoefficients all = track->over_flight(tf, degree);
    return {all.value(Eigen::all, axes), all.rate(Eigen::all, axes),
            all.curvature(Eigen::all, axes)};
  }
  // c + u t_f s: the line's coefficients are k / degree.
  const Eigen::VectorXd line = Eigen::VectorXd::LinSpaced(degree + 1, 0.0, 1.0);
  HeadTrack::FlightCoefficients c{center.transpose().replicate(degree + 1, 1),
                                  Eigen::MatrixXd::Zero(degree + 1, axis_count),
                                  Eigen::MatrixXd::Zero(degree + 1, axis_count)};
  if (moves()) {
    c.rate = line * velocity.transpose();
    c.value += tf * c.rate;
  }
  return c;
}

double squared_distance(const KeepOut& k, const Eigen::VectorXd& point, double t_s) {
  const Eigen::VectorXd center = k.center_at(t_s);
  double sum = k.offset_m2;
  for (std::size_t i = 0; i < k.axes.size(); ++i) {
    const double e = point(k.axes[i]) - center(static_cast<Eigen::Index>(i));
    sum += e * e;
  }
  return sum;
}

int Problem::nodes() const {
  return quadrature_nodes > 0 ? quadrature_nodes : default_quadrature_nodes(degree);
}

Region default_region(const Problem& p) {
  Region r{p.start.position.cwiseMin(p.goal.position), p.start.position.cwiseMax(p.goal.position)};
  const auto include = [&](const Eigen::VectorXd& centre, double radius) {
    for (Eigen::Index a = 0; a < centre.size(); ++a) {
      r.min(a) = std::min(r.min(a), centre(a) - radius);
      r.max(a) = std::max(r.max(a), centre(a) + radius);
    }
  };
  for (const Human& h : p.humans) include(h.head_m.head(p.dimension), 0.0);
  for (const Obstacle& o : p.obstacles) include(o.center, o.radius_m);
  const double margin = std::max(10.0, 0.5 * (r.max - r.min).maxCoeff());
  r.min.array() -= margin;
  r.max.array() += margin;
  if (p.dimension == 3) r.min(2) = std::max(r.min(2), 0.0);
  return r;
}

int default_quadrature_nodes(int degree) {
  return std::max(64, 6 * degree);
}

std::vector<KeepOut> keep_outs(const Problem& p) {
  std::vector<KeepOut> out;
  for (std::size_t i = 0; i < p.humans.size(); ++i) {
    const Human& h = p.humans[i];
    KeepOut k;
    k.center = h.head_m.head(p.dimension);
    k.axes = {0, 1};
    k.radius_m = h.clearance_m;
    k.name = "human " + std::to_string(i + 1);
    if (p.dimension == 3) {
      k.axes = {0, 1, 2};
    } else {
      k.offset_m2 = (p.altitude_m - h.head_m.z()) * (p.altitude_m - h.head_m.z());
    }
    if (h.moves()) k.velocity = h.velocity_mps.head(p.dimension);
    k.track = h.track;
    out.push_back(k);
  }
  for (std::size_t i = 0; i < p.obstacles.size(); ++i) {
    const Obstacle& o = p.obstacles[i];
    KeepOut k;
    k.center = o.center;
    k.axes = {0, 1};
    k.radius_m = o.radius_m;
    k.name = "obstacle " + std::to_string(i + 1);
    if (o.shape == Shape::sphere) k.axes = {0, 1, 2};
    out.push_back(k);
  }
  return out;
}

namespace {

Problem read_document(const Json& doc, const std::string& source) {
  const ProblemReader r{{source}};
  r.only_members(
      doc,
      {"format", "format_version", "description", "dimension", "altitude_m", "start", "goal",
       "limits", "humans", "obstacles", "region_m", "penalty", "polynomial", "initial_guess"},
      "");
  if (doc.contains("format") && doc["format"] != kProblemFormat)
    r.fail("/format", "must be \"" + std::string(kProblemFormat) + "\" (is this a problem file?)");
  if (doc.contains("format_version")) r.integer(doc["format_version"], "/format_version", 1, 1);
  Problem p;
  if (doc.contains("dimension")) p.dimension = r.integer(doc["dimension"], "/dimension", 2, 3);
  if (doc.contains("altitude_m")) {
    if (p.dimension == 3) r.fail("/altitude_m", "applies to 2-D problems only");
    p.altitude_m = r.number(doc["altitude_m"], "/altitude_m", io::range::position);
  }
  p.start = r.endpoint(r.member(doc, "start", ""), "/start", p.dimension);
  p.goal = r.endpoint(r.member(doc, "goal", ""), "/goal", p.dimension);
  r.read_limits(r.member(doc, "limits", ""), p);
  for (const char* list : {"humans", "obstacles"}) {
    if (doc.contains(list) && !doc[list].is_array())
      r.fail(std::string("/") + list, "must be an array");
  }
  for (std::size_t i = 0; doc.contains("humans") && i < doc["humans"].size(); ++i) {
    const std::string pointer = "/humans/" + std::to_string(i);
    p.humans.push_back(r.human(doc["humans"][i], pointer));
    // In the plane the head's height difference is a constant of every distance.
    const Human& h = p.humans.back();
    if (p.dimension == 2 && h.velocity_mps.z() != 0.0)
      r.fail(pointer + "/velocity_mps", "must be 0 in z in a 2-D problem");
    if (p.dimension == 2 && h.track) {
      const Eigen::VectorXd z = h.track->control_points().col(2);
      if (z.maxCoeff() - z.minCoeff() > 1e-9 * (1.0 + z.cwiseAbs().maxCoeff()))
        r.fail(pointer + (doc["humans"][i].contains("track") ? "/track" : "/waypoints"),
               "must keep one height in a 2-D problem");
    }
  }
  for (std::size_t i = 0; doc.contains("obstacles") && i < doc["obstacles"].size(); ++i) {
    p.obstacles.push_back(
        r.obstacle(doc["obstacles"][i], "/obstacles/" + std::to_string(i), p.dimension));
  }
  p.region = doc.contains("region_m") ? r.region(doc["region_m"], p.dimension) : default_region(p);
  if (doc.contains("penalty")) r.read_penalty(doc["penalty"], p);
  if (doc.contains("polynomial")) r.read_polynomial(doc["polynomial"], p);
  if (doc.contains("initial_guess")) {
    r.only_members(doc["initial_guess"], {"control_points_m", "duration_s"}, "/initial_guess");
    p.initial_guess = r.guess(doc["initial_guess"], "/initial_guess", p.degree, p.dimension);
  }
  if ((p.goal.position - p.start.position).norm() == 0.0 && p.start.velocity.isZero() &&
      p.goal.velocity.isZero()) {
    r.fail("/goal/position_m", "equals the start: there is nothing to plan");
  }
  check_endpoints(p, r);
  check_people_outside_obstacles(p, r);
  check_tracks(p, r);
  return p;
}

}  // namespace

Problem problem_from_json(const Json& doc, const std::string& source) {
  return io::guard_document(source, [&] { return read_document(doc, source); });
}

namespace {
void check_path_format(const ProblemReader& r, const io::Json& path) {
  if (!path.is_object() || !path.contains("format") || path["format"] != kPathFormat)
    r.fail("/format", "must be \"" + std::string(kPathFormat) + "\" (is this path-plan's output?)");
  if (path.contains("format_version")) r.integer(path["format_version"], "/format_version", 1, 1);
}
}  // namespace

InitialGuess guess_from_path(const io::Json& path, const std::string& source, int degree,
                             int dimension) {
  return io::guard_document(source, [&] {
    const ProblemReader r{{source}};
    check_path_format(r, path);
    return elevated(r.guess(path, "", degree, dimension), degree);
  });
}

InitialGuess path_trajectory(const io::Json& path, const std::string& source, int dimension) {
  return io::guard_document(source, [&] {
    const ProblemReader r{{source}};
    check_path_format(r, path);
    if (path.contains("dimension") && path["dimension"] != dimension) {
      r.fail("/dimension",
             "is " + path["dimension"].dump() + ", the problem's is " + std::to_string(dimension));
    }
    const InitialGuess g = r.guess(path, "", kMaxDegree, dimension);
    // The features of a state need velocities in their range: a duration far too short for
    // its control points gives speeds that no model can be evaluated at.
    const Trajectory t{g.control_points, g.duration_s};
    const bernstein::Points velocity = t.velocity_points();
    double fastest = 0.0;
    for (Eigen::Index k = 0; k < velocity.rows(); ++k)
      fastest = std::max(fastest, velocity.row(k).norm());
    if (!(fastest <= io::range::velocity.highest)) {
      r.fail("/duration_s", "is too short for the control points: speeds up to " +
                                io::format_general(fastest, 3) + " m/s (the " +
                                io::range::velocity.describe() + ")");
    }
    return g;
  });
}

Problem read_problem(const std::string& path) {
  return problem_from_json(io::read_json(path), io::display_name(path));
}

Eigen::Vector3d to_world(const Problem& p, const Eigen::VectorXd& point, bool velocity) {
  if (p.dimension == 3) return point;
  return {point(0), point(1), velocity ? 0.0 : p.altitude_m};
}

void apply_overrides(const Overrides& o, Problem& p) {
  if (o.threshold) p.threshold = *o.threshold;
  if (o.gamma) p.gamma = *o.gamma;
  if (o.max_arousal) p.max_arousal = *o.max_arousal;
  if (o.nodes) p.quadrature_nodes = *o.nodes;
  if (o.degree) {
    if (p.initial_guess && p.initial_guess->control_points.rows() > *o.degree + 1)
      io::fail_usage(io::option("degree") + " is below the degree of the problem's initial guess");
    p.degree = *o.degree;
  }
}

std::optional<model::ArousalModel> read_model_for(const Problem& p, const std::string& path) {
  if (!path.empty()) return model::read_model(path);
  if (p.needs_model()) {
    io::fail_usage(
        "the problem has humans and gamma > 0 or an arousal cap: give the arousal model with " +
        io::option("model"));
  }
  return std::nullopt;
}

}  // namespace saferoute::plan
