// The paper's feature vector x in R^8, from the robot's and the head's position and
// velocity. feature-extract (on flight logs) and path-plan (on planned trajectories) both
// call this one function, so a model trained on extracted features means the same thing
// in the planner. It is a template so that path-plan can evaluate it with automatic
// differentiation scalars.
//
// Frame: the scene's world frame (x forward along the participant's forward road, y to
// the left, z up; metres). Position and velocity are those of the robot relative to the
// head; d is their distance, ddot = d(d)/dt = (r . v) / d.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "io/ranges.hpp"

namespace saferoute::features {

inline constexpr std::size_t kFeatureCount = 8;

// Column names as written by feature-extract, in the order of the feature vector.
inline constexpr std::array<std::string_view, kFeatureCount> kFeatureNames = {
    "d_m", "ddot_mps", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps"};

enum FeatureIndex : std::size_t { kD = 0, kDdot, kX, kY, kZ, kVx, kVy, kVz };

// The physical range of each feature, checked where samples are read and written.
inline const io::Range& feature_range(std::size_t f) {
  switch (f) {
    case kD:
      return io::range::distance;
    case kDdot:
      return io::range::distance_rate;
    case kX:
    case kY:
    case kZ:
      return io::range::position;
    default:
      return io::range::velocity;
  }
}

template <typename Scalar>
using Vec3 = std::array<Scalar, 3>;

template <typename Scalar>
using FeatureVector = std::array<Scalar, kFeatureCount>;

// Below this distance (m) ddot is taken as 0: the direction to the head is undefined
// there, and no real flight comes within a millimetre of a head.
inline constexpr double kMinDistanceForRate = 1e-6;

template <typename Scalar>
FeatureVector<Scalar> compute_features(const Vec3<Scalar>& robot_position,
                                       const Vec3<Scalar>& robot_velocity,
                                       const Vec3<double>& head_position,
                                       const Vec3<double>& head_velocity = {0.0, 0.0, 0.0}) {
  using std::sqrt;
  FeatureVector<Scalar> x{};
  Scalar squared_distance = Scalar(0.0);
  Scalar radial = Scalar(0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    x[kX + i] = robot_position[i] - head_position[i];
    x[kVx + i] = robot_velocity[i] - head_velocity[i];
    squared_distance += x[kX + i] * x[kX + i];
    radial += x[kX + i] * x[kVx + i];
  }
  x[kD] = sqrt(squared_distance);
  x[kDdot] = x[kD] > kMinDistanceForRate ? Scalar(radial / x[kD]) : Scalar(0.0);
  return x;
}

}  // namespace saferoute::features
