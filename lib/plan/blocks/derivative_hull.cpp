#include <cmath>
#include <memory>

#include "plan/blocks/blocks.hpp"
#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan::blocks {
namespace {

// |A_r P|^2 / (limit T^order)^2 - (t_f / T)^(2 order) <= 0 for each row A_r of the map from
// the control points to the control points of the order-th derivative curve's pieces
// (times t_f^order).
class DerivativeHullBlock : public ConstraintBlock {
 public:
  static std::unique_ptr<DerivativeHullBlock> make(const std::string& name, const Problem& p,
                                                   int order, double limit,
                                                   const std::vector<double>& breaks,
                                                   double reference_time, double margin) {
    const int n = p.degree, degree = n - order;
    Eigen::MatrixXd to_derivative = Eigen::MatrixXd::Identity(n + 1, n + 1);
    for (int k = 0; k < order; ++k)
      to_derivative = bernstein::derivative_matrix(n - k) * to_derivative;
    std::vector<Eigen::RowVectorXd> rows;
    for (std::size_t s = 0; s + 1 < breaks.size(); ++s) {
      const Eigen::MatrixXd piece =
          bernstein::piece_matrix(degree, breaks[s], breaks[s + 1]) * to_derivative;
      // A piece's first control point is the previous piece's last: imposed once.
      for (int r = s == 0 ? 0 : 1; r <= degree; ++r) rows.push_back(piece.row(r));
    }
    // The velocity's first and last control points are the boundary velocities, fixed by
    // the boundary block and checked against the limit when the problem is read.
    if (order == 1) {
      rows.erase(rows.end() - 1);
      rows.erase(rows.begin());
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), n + 1);
    for (std::size_t r = 0; r < rows.size(); ++r) a.row(static_cast<Eigen::Index>(r)) = rows[r];
    const double scale = 1.0 / std::pow(limit * std::pow(reference_time, order), 2);
    return std::unique_ptr<DerivativeHullBlock>(new DerivativeHullBlock(
        name, std::move(a), order, scale, reference_time, p.dimension, margin));
  }

  void values(const Point& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const Eigen::MatrixXd image = map_ * x.control_points;
    out = image.rowwise().squaredNorm() * scale_ -
          Eigen::VectorXd::Constant(rows(), std::pow(x.duration_s / big_t_, 2 * order_));
  }
  void jacobian(const Point& x, const JacobianSink& sink) const override {
    const Eigen::MatrixXd image = map_ * x.control_points;
    const int power = 2 * order_, tf = static_cast<int>(map_.cols()) * dimension_;
    const double d_tf = -power * std::pow(x.duration_s, power - 1) / std::pow(big_t_, power);
    for (int r = 0; r < rows(); ++r) {
      for (Eigen::Index k = 0; k < map_.cols(); ++k) {
        if (map_(r, k) == 0.0) continue;  // structural: the map does not depend on x
        for (int a = 0; a < dimension_; ++a)
          sink(r, column(static_cast<int>(k), a, dimension_),
               2.0 * scale_ * image(r, a) * map_(r, k));
      }
      sink(r, tf, d_tf);
    }
  }
  void add_hessian(const Point& x, const Eigen::Ref<const Eigen::VectorXd>& weights,
                   Eigen::MatrixXd& hessian) const override {
    const Eigen::MatrixXd quadratic = 2.0 * scale_ * map_.transpose() * weights.asDiagonal() * map_;
    const Eigen::Index points = map_.cols();
    for (int a = 0; a < dimension_; ++a)
      hessian(Eigen::seqN(a, points, dimension_), Eigen::seqN(a, points, dimension_)) += quadratic;
    const int power = 2 * order_;
    hessian(points * dimension_, points * dimension_) -= weights.sum() * power * (power - 1) *
                                                         std::pow(x.duration_s, power - 2) /
                                                         std::pow(big_t_, power);
  }

 private:
  DerivativeHullBlock(const std::string& name, Eigen::MatrixXd map, int order, double scale,
                      double big_t, int dimension, double margin)
      : ConstraintBlock(name, Eigen::VectorXd::Constant(map.rows(), -kInfinity),
                        Eigen::VectorXd::Constant(map.rows(), -margin)),
        map_(std::move(map)),
        order_(order),
        scale_(scale),
        big_t_(big_t),
        dimension_(dimension) {}

  Eigen::MatrixXd map_;  // rows A_r over the N + 1 control points
  int order_;
  double scale_, big_t_;
  int dimension_;
};

}  // namespace

std::unique_ptr<ConstraintBlock> make_derivative_hull(const std::string& name, const Problem& p,
                                                      int order, double limit,
                                                      const std::vector<double>& breaks,
                                                      double reference_time, double margin) {
  return DerivativeHullBlock::make(name, p, order, limit, breaks, reference_time, margin);
}

}  // namespace saferoute::plan::blocks
