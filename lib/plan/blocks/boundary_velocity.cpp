#include <cmath>
#include <memory>

#include "plan/blocks/blocks.hpp"
#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan::blocks {
namespace {

class BoundaryVelocityBlock : public ConstraintBlock {
 public:
  explicit BoundaryVelocityBlock(const Problem& p)
      : ConstraintBlock("boundary velocity", Eigen::VectorXd::Zero(2 * p.dimension),
                        Eigen::VectorXd::Zero(2 * p.dimension)),
        problem_(p) {}

  // N (P_1 - P_0) - v_0 t_f and N (P_N - P_{N-1}) - v_f t_f, per axis (m).
  void values(const Point& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const bernstein::Points& p = x.control_points;
    const int n = problem_.degree, d = problem_.dimension;
    for (int a = 0; a < d; ++a) {
      out(a) = n * (p(1, a) - p(0, a)) - problem_.start.velocity(a) * x.duration_s;
      out(d + a) = n * (p(n, a) - p(n - 1, a)) - problem_.goal.velocity(a) * x.duration_s;
    }
  }
  void jacobian(const Point&, const JacobianSink& sink) const override {
    const int n = problem_.degree, d = problem_.dimension, tf = (n + 1) * d;
    for (int a = 0; a < d; ++a) {
      sink(a, column(0, a, d), -n);
      sink(a, column(1, a, d), n);
      sink(a, tf, -problem_.start.velocity(a));
      sink(d + a, column(n - 1, a, d), -n);
      sink(d + a, column(n, a, d), n);
      sink(d + a, tf, -problem_.goal.velocity(a));
    }
  }
  void add_hessian(const Point&, const Eigen::Ref<const Eigen::VectorXd>&,
                   Eigen::MatrixXd&) const override {}  // linear

 private:
  const Problem& problem_;
};

}  // namespace

std::unique_ptr<ConstraintBlock> make_boundary_velocity(const Problem& p) {
  return std::make_unique<BoundaryVelocityBlock>(p);
}

}  // namespace saferoute::plan::blocks
