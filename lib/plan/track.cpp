#include "plan/track.hpp"

#include <algorithm>
#include <cmath>

#include "bernstein/bernstein.hpp"

namespace saferoute::plan {
namespace {

// Coefficients c_i of degree m - k, times s^k, as a curve of degree m: s^k b_i^(m-k)(s) =
// C(m-k, i) / C(m, i+k) b_(i+k)^m(s).
Eigen::MatrixXd times_power_of_s(const Eigen::MatrixXd& c, int k) {
  const int m = static_cast<int>(c.rows()) - 1 + k;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(m + 1, c.cols());
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    const int at = static_cast<int>(i);
    out.row(at + k) = c.row(i) * (bernstein::binomial(m - k, at) / bernstein::binomial(m, at + k));
  }
  return out;
}

}  // namespace

HeadTrack::HeadTrack(Eigen::MatrixXd control_points, double duration_s)
    : control_points_(std::move(control_points)), duration_(duration_s) {
  derivatives_.push_back(control_points_);
  for (int order = 1; order <= 3; ++order) {
    const Eigen::MatrixXd& previous = derivatives_.back();
    const int degree = static_cast<int>(previous.rows()) - 1;
    derivatives_.push_back(
        degree == 0 ? Eigen::MatrixXd(Eigen::MatrixXd::Zero(1, 3))
                    : Eigen::MatrixXd(bernstein::derivative_matrix(degree) * previous / duration_));
  }
}

Eigen::Vector3d HeadTrack::derivative(int order, double t_s) const {
  const bool outside = t_s < 0.0 || t_s > duration_;
  if (outside && order > 0) return Eigen::Vector3d::Zero();
  const double u = std::clamp(t_s / duration_, 0.0, 1.0);
  return bernstein::evaluate(derivatives_.at(static_cast<std::size_t>(order)), u).transpose();
}

double HeadTrack::max_speed_mps() const {
  return bernstein::max_norm(derivatives_[1]).upper;
}

HeadTrack HeadTrack::after(double t_s) const {
  return {bernstein::piece_matrix(degree(), t_s / duration_, 1.0) * control_points_,
          duration_ - t_s};
}

HeadTrack::FlightCoefficients HeadTrack::over_flight(double tf, int degree) const {
  const double rho = std::clamp(tf / duration_, 1e-300, 1.0);
  const int m = this->degree();
  const auto piece = [&](int order) {
    const Eigen::MatrixXd& c = derivatives_[static_cast<std::size_t>(order)];
    const int d = static_cast<int>(c.rows()) - 1;
    // The derivative of order k of h(s t_f) by t_f is s^k h^(k)(s t_f).
    if (m - order < 0) return Eigen::MatrixXd(Eigen::MatrixXd::Zero(degree + 1, 3));
    const Eigen::MatrixXd left = bernstein::piece_matrix(d, 0.0, rho) * c;
    return bernstein::elevated(times_power_of_s(left, order), degree);
  };
  return {piece(0), piece(1), piece(2)};
}

FittedTrack fit_waypoints(const std::vector<double>& times_s, const Eigen::MatrixXd& positions,
                          int degree) {
  constexpr int kPerSegment = 64;
  const double duration = times_s.back();
  const std::size_t segments = times_s.size() - 1;
  Eigen::VectorXd u(static_cast<Eigen::Index>(segments * kPerSegment + 1));
  Eigen::MatrixXd walk(u.size(), 3);
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < segments; ++i) {
    for (int k = 0; k < kPerSegment; ++k, ++row) {
      const double f = static_cast<double>(k) / kPerSegment;
      u(row) = ((1.0 - f) * times_s[i] + f * times_s[i + 1]) / duration;
      walk.row(row) = (1.0 - f) * positions.row(static_cast<Eigen::Index>(i)) +
                      f * positions.row(static_cast<Eigen::Index>(i + 1));
    }
  }
  u(row) = 1.0;
  walk.row(row) = positions.row(positions.rows() - 1);
  const Eigen::MatrixXd basis = bernstein::value_matrix(degree, u);
  HeadTrack track(basis.colPivHouseholderQr().solve(walk), duration);

  double deviation = 0.0;
  for (std::size_t i = 0; i < segments; ++i) {
    Eigen::MatrixXd ends(2, 3);
    ends << positions.row(static_cast<Eigen::Index>(i)),
        positions.row(static_cast<Eigen::Index>(i + 1));
    const Eigen::MatrixXd fit =
        bernstein::piece_matrix(degree, times_s[i] / duration, times_s[i + 1] / duration) *
        track.control_points();
    deviation =
        std::max(deviation, bernstein::max_norm(fit - bernstein::elevated(ends, degree)).upper);
  }
  return {std::move(track), deviation};
}

}  // namespace saferoute::plan
