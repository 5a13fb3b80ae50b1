// A robot flight at the intersection: a planar route (straight legs joined by a circular
// fillet) at a fixed altitude, flown with a time-optimal speed profile under a cruise
// speed, a longitudinal acceleration limit and a lateral (centripetal) acceleration limit.
// The state at any time is exact (piecewise constant acceleration along the path).
#pragma once

#include <array>
#include <vector>

namespace saferoute::sim {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;

struct RouteSpec {
  Vec2 entry_direction;    // unit vector from the junction out along the road flown in on
  Vec2 exit_direction;     // unit vector from the junction out along the road flown out on
  Vec2 pass_point_m;       // where the two legs meet (the route passes near it)
  double corner_radius_m;  // fillet radius of the turn (ignored for a straight route)
  double road_length_m;    // the robot appears/disappears this far out along each road
  double altitude_m;
};

struct MotionLimits {
  double cruise_speed_mps;
  double max_accel_mps2;          // along the path
  double max_lateral_accel_mps2;  // v^2 / R on the fillet
};

struct RobotState {
  Vec3 position_m;
  Vec3 velocity_mps;
  double speed_mps;
};

class FlightPath {
 public:
  FlightPath(const RouteSpec& route, const MotionLimits& limits);

  double duration_s() const { return time_.back(); }
  double length_m() const { return length_; }
  // State at time t in [0, duration] (clamped outside).
  RobotState state_at(double t) const;
  // The point of the route closest to `point` (sampled every 1 cm): its distance, in m.
  double closest_distance_m(const Vec3& point) const;

 private:
  struct Segment {  // a line (radius 0) or a circular arc
    Vec2 start;
    Vec2 direction;  // unit tangent at start
    double length;
    Vec2 centre;    // arcs only
    double radius;  // 0 for a line
    double turn;    // +1 counter-clockwise, -1 clockwise (arcs)
  };
  struct PathPoint {
    Vec2 point;
    Vec2 tangent;  // unit
  };
  PathPoint point_at(double s) const;

  std::vector<Segment> segments_;
  double length_ = 0.0;
  double altitude_ = 0.0;
  // Speed profile on a fine arc-length grid: s_[i], v_[i], time_[i].
  std::vector<double> s_, v_, time_;
};

}  // namespace saferoute::sim
