// A planned trajectory: a Bernstein polynomial curve in the planning space (2-D or 3-D)
// over [0, duration], p(t) = sum_k P_k b_k^N(t / t_f).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "bernstein/bernstein.hpp"

namespace saferoute::plan {

struct Trajectory {
  bernstein::Points control_points;  // (N + 1) x dimension (m)
  double duration_s = 0.0;

  int degree() const { return static_cast<int>(control_points.rows()) - 1; }
  // The control points of the velocity (degree N - 1, m/s) and acceleration (N - 2, m/s^2).
  bernstein::Points velocity_points() const;
  bernstein::Points acceleration_points() const;
};

struct State {
  Eigen::VectorXd position, velocity, acceleration;  // m, m/s, m/s^2
  double t_s = 0.0;                                  // the time of the flight (s)
};
// The states of one trajectory at normalised times s in [0, 1]: the derivative control
// points are built once, not per state (the dense checks evaluate thousands of states).
// The acceleration only when asked for (the arousal model needs position and velocity);
// else State::acceleration is empty.
class StateEvaluator {
 public:
  explicit StateEvaluator(const Trajectory& trajectory, bool with_acceleration = false);
  State at(double s) const;

 private:
  const Trajectory& trajectory_;
  bernstein::Points velocity_, acceleration_;
};
// The states at `count` >= 2 uniform times from 0 to t_f (the derivative control points
// are built once, not per sample).
std::vector<State> sample_uniformly(const Trajectory& trajectory, int count);

}  // namespace saferoute::plan
