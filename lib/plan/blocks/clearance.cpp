#include <cmath>
#include <memory>

#include "plan/blocks/blocks.hpp"
#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan::blocks {
namespace {

// Coefficient i of |Q(s) - q(s t_f)|^2 + offset on each piece, Q = S E P the path raised to
// the relative curve's degree D (N, or a tracked person's degree if higher) and cut to the
// piece, is offset + sum over the constrained axes of e' W_i e with e = Q_axis - S q_axis
// and W_i(a, b) = C(D,a) C(D,b) / C(2D,a+b) where a + b = i; scaled by 1 / r^2, it must be
// >= 1. q's coefficients (KeepOut::over_flight) are fixed for an obstacle or a seated
// person, q_0 + u t_f l for a walking one (l = (0, 1/D, ..., 1)), a track's piece on
// [0, t_f / D] for a tracked one: p(s) - q(s t_f) is again a Bernstein polynomial, e is
// linear in P and smooth in t_f, and the same coefficients bound the distance on the
// continuous curve.
class ClearanceBlock : public ConstraintBlock {
 public:
  ClearanceBlock(const KeepOut& k, const Problem& p, double margin,
                 const std::vector<double>& breaks)
      : ConstraintBlock("clearance " + k.name,
                        Eigen::VectorXd::Constant(rows_for(k, p, breaks), margin),
                        Eigen::VectorXd::Constant(rows_for(k, p, breaks), kInfinity)),
        keep_out_(k),
        path_degree_(p.degree),
        degree_(degree_of(k, p)),
        dimension_(p.dimension),
        scale_(1.0 / (k.radius_m * k.radius_m)) {
    const int n = degree_;
    const Eigen::MatrixXd raise = bernstein::elevation_matrix(p.degree, n - p.degree);
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
      head_pieces_.push_back(bernstein::piece_matrix(n, breaks[i], breaks[i + 1]));
      pieces_.push_back(head_pieces_.back() * raise);
    }
    weights_.resize(n + 1, n + 1);
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b)
        weights_(a, b) = bernstein::binomial(n, a) * bernstein::binomial(n, b) /
                         bernstein::binomial(2 * n, a + b);
    if (!k.moves()) fixed_ = k.over_flight(0.0, n);
  }

  void values(const Point& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const int n = degree_;
    HeadTrack::FlightCoefficients moving;
    const HeadTrack::FlightCoefficients& q = centre(x.duration_s, moving);
    int row = 0;
    for (std::size_t s = 0; s < pieces_.size(); ++s) {
      const Eigen::MatrixXd e = offsets(s, x, q);
      for (int i = 0; i <= 2 * n; ++i, ++row) {
        double coefficient = keep_out_.offset_m2;
        for (int a = std::max(0, i - n); a <= std::min(i, n); ++a)
          coefficient += weights_(a, i - a) * e.row(a).dot(e.row(i - a));
        out(row) = coefficient * scale_ - 1.0;
      }
    }
  }
  // d coefficient_i / dQ_a = 2 W(a, i - a) e_{i-a}; by P: (S E)' times that; by t_f: minus
  // that times S q's rate.
  // Per piece and axis, the rows' derivatives by Q form one (2D + 1) x (D + 1) matrix, and
  // one product with S E gives those by P.
  void jacobian(const Point& x, const JacobianSink& sink) const override {
    const int n = degree_, tf = (path_degree_ + 1) * dimension_;
    const bool moves = keep_out_.moves();
    HeadTrack::FlightCoefficients moving;
    const HeadTrack::FlightCoefficients& q = centre(x.duration_s, moving);
    int first_row = 0;
    Eigen::MatrixXd d_q(2 * n + 1, n + 1);
    for (std::size_t s = 0; s < pieces_.size(); ++s) {
      const Eigen::MatrixXd e = offsets(s, x, q);
      const Eigen::MatrixXd rate =
          moves ? Eigen::MatrixXd(head_pieces_[s] * q.rate) : Eigen::MatrixXd();
      Eigen::VectorXd d_tf = Eigen::VectorXd::Zero(2 * n + 1);
      for (std::size_t ax = 0; ax < keep_out_.axes.size(); ++ax) {
        const auto a_col = static_cast<Eigen::Index>(ax);
        d_q.setZero();
        for (int i = 0; i <= 2 * n; ++i)
          for (int a = std::max(0, i - n); a <= std::min(i, n); ++a)
            d_q(i, a) = 2.0 * weights_(a, i - a) * e(i - a, a_col);
        const Eigen::MatrixXd d_p = d_q * pieces_[s];
        for (int i = 0; i <= 2 * n; ++i)
          for (int k = 0; k <= path_degree_; ++k)
            sink(first_row + i, column(k, keep_out_.axes[ax], dimension_), d_p(i, k) * scale_);
        if (moves) d_tf -= d_q * rate.col(a_col);
      }
      if (moves)
        for (int i = 0; i <= 2 * n; ++i) sink(first_row + i, tf, d_tf(i) * scale_);
      first_row += 2 * n + 1;
    }
  }
  // sum_i w_i 2 (S E)' W_i (S E) / r^2 on each constrained axis, with (sum_i w_i W_i)(a, b) =
  // w_{a+b} W(a, b) =: V.
  // With a moving centre, de/dt_f = -r and d2e/dt_f2 = -c (r, c: S times q's rate and
  // curvature): the P-t_f entries -2 (S E)' V r and the t_f-t_f entry 2 (r' V r - e' V c).
  void add_hessian(const Point& x, const Eigen::Ref<const Eigen::VectorXd>& weights,
                   Eigen::MatrixXd& hessian) const override {
    const int n = degree_, points = path_degree_ + 1, tf = points * dimension_;
    const auto axes = static_cast<Eigen::Index>(keep_out_.axes.size());
    const bool moves = keep_out_.moves();
    const HeadTrack::FlightCoefficients q =
        moves ? keep_out_.over_flight(x.duration_s, n) : HeadTrack::FlightCoefficients{};
    Eigen::MatrixXd quadratic = Eigen::MatrixXd::Zero(points, points);
    Eigen::MatrixXd mixed = Eigen::MatrixXd::Zero(points, axes);  // sum (S E)' V r
    double time_time = 0.0;                                       // sum r' V r - e' V c
    for (std::size_t s = 0; s < pieces_.size(); ++s) {
      Eigen::MatrixXd weighted(n + 1, n + 1);
      for (int a = 0; a <= n; ++a)
        for (int b = 0; b <= n; ++b)
          weighted(a, b) =
              weights(static_cast<Eigen::Index>(s) * (2 * n + 1) + a + b) * weights_(a, b);
      quadratic += pieces_[s].transpose() * weighted * pieces_[s];
      if (!moves) continue;
      const Eigen::MatrixXd rate = head_pieces_[s] * q.rate;
      const Eigen::MatrixXd weighted_rate = weighted * rate;
      mixed += pieces_[s].transpose() * weighted_rate;
      time_time +=
          (rate.array() * weighted_rate.array()).sum() -
          (offsets(s, x, q).array() * (weighted * head_pieces_[s] * q.curvature).array()).sum();
    }
    quadratic *= 2.0 * scale_;
    for (Eigen::Index ax = 0; ax < axes; ++ax) {
      const int axis = keep_out_.axes[static_cast<std::size_t>(ax)];
      hessian(Eigen::seqN(axis, points, dimension_), Eigen::seqN(axis, points, dimension_)) +=
          quadratic;
      if (!moves) continue;
      for (int k = 0; k < points; ++k) {
        const double entry = -2.0 * scale_ * mixed(k, ax);
        hessian(column(k, axis, dimension_), tf) += entry;
        hessian(tf, column(k, axis, dimension_)) += entry;
      }
    }
    if (moves) hessian(tf, tf) += 2.0 * scale_ * time_time;
  }

 private:
  static int degree_of(const KeepOut& k, const Problem& p) { return k.relative_degree(p.degree); }
  // The centre's coefficients at t_f: a moving centre's computed into `moving`, a fixed
  // one's kept from the start (every evaluation needs them).
  const HeadTrack::FlightCoefficients& centre(double tf,
                                              HeadTrack::FlightCoefficients& moving) const {
    if (!keep_out_.moves()) return fixed_;
    moving = keep_out_.over_flight(tf, degree_);
    return moving;
  }
  static Eigen::Index rows_for(const KeepOut& k, const Problem& p,
                               const std::vector<double>& breaks) {
    return static_cast<Eigen::Index>(breaks.size() - 1) * (2 * degree_of(k, p) + 1);
  }
  // e = S E P_axis - S q on piece s, per constrained axis.
  Eigen::MatrixXd offsets(std::size_t s, const Point& x,
                          const HeadTrack::FlightCoefficients& q) const {
    // A fixed centre's coefficients are its position on every piece (S's rows sum to 1).
    Eigen::MatrixXd e =
        keep_out_.moves() ? Eigen::MatrixXd(-head_pieces_[s] * q.value) : Eigen::MatrixXd(-q.value);
    for (std::size_t ax = 0; ax < keep_out_.axes.size(); ++ax)
      e.col(static_cast<Eigen::Index>(ax)) += pieces_[s] * x.control_points.col(keep_out_.axes[ax]);
    return e;
  }

  KeepOut keep_out_;
  int path_degree_, degree_, dimension_;  // N, and D of the relative curve
  HeadTrack::FlightCoefficients fixed_;   // a fixed centre's coefficients
  double scale_;
  std::vector<Eigen::MatrixXd> pieces_;       // S E: (D + 1) x (N + 1) per piece
  std::vector<Eigen::MatrixXd> head_pieces_;  // S: (D + 1) x (D + 1) per piece
  Eigen::MatrixXd weights_;                   // W(a, b)
};

}  // namespace

std::unique_ptr<ConstraintBlock> make_clearance(const KeepOut& k, const Problem& p, double margin,
                                                const std::vector<double>& breaks) {
  return std::make_unique<ClearanceBlock>(k, p, margin, breaks);
}

}  // namespace saferoute::plan::blocks
