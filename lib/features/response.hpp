// The simulator's attentive arousal response to the robot, as a function of two features:
// the distance d (m) and its rate ddot (m/s),
//   r(d, ddot) = exp(-d / distance_scale) * (1 + approach_gain * s_w(-ddot) / approach_speed_scale)
// with s_w(u) = w log(1 + exp(u / w)) the softplus of width w (m/s), a smooth max(0, u):
// it exceeds max(0, u) by at most w log 2, at u = 0, and by under 1e-8 w for |u| > 20 w;
// w = 0 is max(0, u) itself. vr-simulate makes its participants' arousal from it, and the
// truth model (model kind simulator-response) plans and scores with the same function,
// so that the oracle optimises exactly what the simulator's people respond to; its
// second derivatives are continuous for w > 0, which the planner's Newton steps need.
#pragma once

#include <algorithm>
#include <cmath>

namespace saferoute::features {

struct ResponseShape {
  double distance_scale_m = 8.0;
  double approach_gain = 0.6;
  double approach_speed_scale_mps = 4.0;
  double approach_smoothing_mps = 0.25;  // w; 0 for the hinge max(0, -ddot)
};

// r and its partial derivatives in (d, ddot).
struct ResponseValue {
  double value = 0.0;
  double d = 0.0, ddot = 0.0;                       // dr/dd, dr/dddot
  double d_d = 0.0, d_ddot = 0.0, ddot_ddot = 0.0;  // second derivatives
};

// s_w(u), s_w'(u), s_w''(u); for large |u| / w in the forms that do not overflow.
struct Softplus {
  double value, slope, curvature;
};
inline Softplus softplus(double u, double w) {
  if (w <= 0.0) return {std::max(0.0, u), u > 0.0 ? 1.0 : 0.0, 0.0};
  const double z = u / w;
  const double sigmoid = z >= 0.0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
  const double value = z > 0.0 ? u + w * std::log1p(std::exp(-z)) : w * std::log1p(std::exp(z));
  return {value, sigmoid, sigmoid * (1.0 - sigmoid) / w};
}

inline ResponseValue robot_response(double distance_m, double distance_rate_mps,
                                    const ResponseShape& shape) {
  const double scale = shape.distance_scale_m;
  const double k = shape.approach_gain / shape.approach_speed_scale_mps;
  const double falloff = std::exp(-distance_m / scale);
  const Softplus s = softplus(-distance_rate_mps, shape.approach_smoothing_mps);
  const double approach = 1.0 + k * s.value;
  // d/dddot of s(-ddot) is -s'; the second derivative is s''.
  const double approach_rate = -k * s.slope, approach_curvature = k * s.curvature;
  ResponseValue r;
  r.value = falloff * approach;
  r.d = -r.value / scale;
  r.d_d = r.value / (scale * scale);
  r.ddot = falloff * approach_rate;
  r.d_ddot = -r.ddot / scale;
  r.ddot_ddot = falloff * approach_curvature;
  return r;
}

}  // namespace saferoute::features
