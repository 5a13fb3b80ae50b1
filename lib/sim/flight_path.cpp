#include "sim/flight_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace saferoute::sim {
namespace {

constexpr double kProfileStep_m = 0.05;  // arc-length resolution of the speed profile

Vec2 add(const Vec2& a, const Vec2& b, double scale = 1.0) {
  return {a[0] + scale * b[0], a[1] + scale * b[1]};
}
double dot(const Vec2& a, const Vec2& b) {
  return a[0] * b[0] + a[1] * b[1];
}
double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}
double norm(const Vec2& a) {
  return std::sqrt(dot(a, a));
}

Vec2 unit(const Vec2& a) {
  const double n = norm(a);
  if (!(n > 0.0)) throw std::invalid_argument("flight path: zero direction vector");
  return {a[0] / n, a[1] / n};
}

}  // namespace

FlightPath::FlightPath(const RouteSpec& route, const MotionLimits& limits)
    : altitude_(route.altitude_m) {
  if (!(limits.cruise_speed_mps > 0 && limits.max_accel_mps2 > 0 &&
        limits.max_lateral_accel_mps2 > 0)) {
    throw std::invalid_argument("flight path: speed and acceleration limits must be positive");
  }
  const Vec2 u_in = unit(route.entry_direction);
  const Vec2 u_out = unit(route.exit_direction);
  const Vec2& c = route.pass_point_m;
  const Vec2 d_in = {-u_in[0], -u_in[1]};  // heading while flying in
  const double deflection = std::acos(std::clamp(dot(d_in, u_out), -1.0, 1.0));
  if (deflection > 0.99 * M_PI)
    throw std::invalid_argument("flight path: route turns back on itself");
  const bool straight = deflection < 1e-9 || route.corner_radius_m <= 0.0;
  const double tangent_length = straight ? 0.0 : route.corner_radius_m * std::tan(deflection / 2);
  if (tangent_length >= route.road_length_m) {
    throw std::invalid_argument("flight path: corner radius too large for the road length");
  }
  const Vec2 p1 = add(c, u_in, tangent_length);
  const Vec2 p2 = add(c, u_out, tangent_length);
  const Vec2 start = add(c, u_in, route.road_length_m);
  segments_.push_back({start, d_in, route.road_length_m - tangent_length, {0, 0}, 0.0, 0.0});
  if (!straight) {
    const double turn = cross(d_in, u_out) > 0 ? 1.0 : -1.0;
    const Vec2 left_normal = {-d_in[1], d_in[0]};
    const Vec2 centre = add(p1, left_normal, turn * route.corner_radius_m);
    segments_.push_back(
        {p1, d_in, route.corner_radius_m * deflection, centre, route.corner_radius_m, turn});
  }
  segments_.push_back({p2, u_out, route.road_length_m - tangent_length, {0, 0}, 0.0, 0.0});
  for (const Segment& seg : segments_) length_ += seg.length;

  // Time-optimal speed profile: cap by cruise speed and lateral acceleration, then a
  // forward and a backward pass bound the longitudinal acceleration. The robot enters and
  // leaves at cruise speed (it is already flying when it appears far away).
  const auto n = static_cast<std::size_t>(std::ceil(length_ / kProfileStep_m)) + 1;
  const double ds = length_ / static_cast<double>(n - 1);
  s_.resize(n);
  v_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s_[i] = ds * static_cast<double>(i);
    double along = s_[i];
    double cap = limits.cruise_speed_mps;
    for (const Segment& seg : segments_) {
      if (along <= seg.length + 1e-12) {
        if (seg.radius > 0)
          cap = std::min(cap, std::sqrt(limits.max_lateral_accel_mps2 * seg.radius));
        break;
      }
      along -= seg.length;
    }
    v_[i] = cap;
  }
  const double two_a_ds = 2.0 * limits.max_accel_mps2 * ds;
  for (std::size_t i = 1; i < n; ++i)
    v_[i] = std::min(v_[i], std::sqrt(v_[i - 1] * v_[i - 1] + two_a_ds));
  for (std::size_t i = n - 1; i-- > 0;)
    v_[i] = std::min(v_[i], std::sqrt(v_[i + 1] * v_[i + 1] + two_a_ds));
  time_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) time_[i] = time_[i - 1] + 2.0 * ds / (v_[i - 1] + v_[i]);
}

FlightPath::PathPoint FlightPath::point_at(double s) const {
  std::size_t k = 0;
  while (k + 1 < segments_.size() && s > segments_[k].length) s -= segments_[k++].length;
  const Segment& seg = segments_[k];
  s = std::clamp(s, 0.0, seg.length);
  if (seg.radius == 0.0) return {add(seg.start, seg.direction, s), seg.direction};
  const double a0 = std::atan2(seg.start[1] - seg.centre[1], seg.start[0] - seg.centre[0]);
  const double a = a0 + seg.turn * s / seg.radius;
  return {{seg.centre[0] + seg.radius * std::cos(a), seg.centre[1] + seg.radius * std::sin(a)},
          {-seg.turn * std::sin(a), seg.turn * std::cos(a)}};
}

RobotState FlightPath::state_at(double t) const {
  t = std::clamp(t, 0.0, time_.back());
  const auto it = std::upper_bound(time_.begin(), time_.end(), t);
  const std::size_t i =
      std::min<std::size_t>(static_cast<std::size_t>(it - time_.begin()), time_.size() - 1) - 1;
  // Constant acceleration over [s_i, s_i+1], since v^2 is linear in s there.
  const double ds = s_[i + 1] - s_[i];
  const double accel = (v_[i + 1] * v_[i + 1] - v_[i] * v_[i]) / (2.0 * ds);
  const double dt = t - time_[i];
  const double s = std::min(s_[i] + v_[i] * dt + 0.5 * accel * dt * dt, s_[i + 1]);
  const double speed = v_[i] + accel * dt;
  const PathPoint at = point_at(s);
  return {{at.point[0], at.point[1], altitude_},
          {speed * at.tangent[0], speed * at.tangent[1], 0.0},
          speed};
}

double FlightPath::closest_distance_m(const Vec3& p) const {
  double best = std::numeric_limits<double>::infinity();
  const auto steps = static_cast<std::size_t>(std::ceil(length_ / 0.01));
  for (std::size_t k = 0; k <= steps; ++k) {
    const Vec2 point =
        point_at(length_ * static_cast<double>(k) / static_cast<double>(steps)).point;
    const double dx = point[0] - p[0], dy = point[1] - p[1], dz = altitude_ - p[2];
    best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  return best;
}

}  // namespace saferoute::sim
