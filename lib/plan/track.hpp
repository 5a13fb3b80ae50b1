// A person's head along a polynomial track over the flight: h(t) = sum_k C_k b_k^m(t / D)
// for t in [0, D] (m the degree, D the duration, C in world coordinates, m), standing at
// h(D) after it. A flight past a tracked person must end by D: the formulation bounds t_f.
//
// Why a polynomial: the clearance guarantee rests on p(s) - h(s t_f) being a Bernstein
// polynomial in the flight's normalised time s, and it is one when h is: its coefficients
// are the track's piece on [0, t_f / D] (de Casteljau), raised to the path's degree.
//
// Waypoints with times are made polynomial by `fit_waypoints`: a least-squares Bernstein
// fit of the piecewise-linear walk. Its largest distance from the walk, computed exactly
// segment by segment, is the fit's deviation; the problem reader adds it to the person's
// clearance, so that the guarantee holds for the walk itself. The cost is that margin (a
// walk that turns sharply needs a high degree or a wider berth) and a clearance block of
// degree max(N, m).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace saferoute::plan {

class HeadTrack {
 public:
  // control_points: (m + 1) x 3 (m), duration_s > 0.
  HeadTrack(Eigen::MatrixXd control_points, double duration_s);

  int degree() const { return static_cast<int>(control_points_.rows()) - 1; }
  double duration_s() const { return duration_; }
  const Eigen::MatrixXd& control_points() const { return control_points_; }

  // The order-th time derivative (0 to 3: position m, velocity m/s, ...) at t_s; before 0
  // and after the duration the person stands where the track begins or ends.
  Eigen::Vector3d derivative(int order, double t_s) const;
  Eigen::Vector3d position(double t_s) const { return derivative(0, t_s); }
  Eigen::Vector3d velocity(double t_s) const { return derivative(1, t_s); }
  // The largest speed on the track (m/s), exactly (the velocity curve's squared norm).
  double max_speed_mps() const;
  // The rest of the track from t_s (0 < t_s < D) on, with t_s as its time 0.
  HeadTrack after(double t_s) const;

  // The Bernstein coefficients of degree `degree` (at least the track's) over s in [0, 1]
  // of s -> h(s t_f) (value) and of its first two derivatives by t_f: s h'(s t_f) (rate)
  // and s^2 h''(s t_f) (curvature); each (degree + 1) x 3. 0 < t_f <= D.
  struct FlightCoefficients {
    Eigen::MatrixXd value, rate, curvature;
  };
  FlightCoefficients over_flight(double tf, int degree) const;

 private:
  Eigen::MatrixXd control_points_;
  double duration_;
  std::vector<Eigen::MatrixXd> derivatives_;  // of orders 0 to 3, in time units
};

struct FittedTrack {
  HeadTrack track;
  double deviation_m;  // the largest distance between the fit and the walk (m)
};
// The least-squares track of `degree` through waypoints (times_s from 0, increasing; one
// 3-D position per row), fitted on 64 points of each segment of the walk between them.
FittedTrack fit_waypoints(const std::vector<double>& times_s, const Eigen::MatrixXd& positions,
                          int degree);

}  // namespace saferoute::plan
