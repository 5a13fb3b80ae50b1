#include <cmath>
#include <memory>

#include "plan/blocks/blocks.hpp"
#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan::blocks {
namespace {

// f_beta(x(t_j)) - e_j - bound <= 0 at nodes t_j, for one human: the arousal cap (bound A,
// no excess variables) or the penalty's excess rows (bound b_a, e_j the excess variables
// from `first_excess` on in Point::excess).
class ArousalNodesBlock : public ConstraintBlock {
 public:
  ArousalNodesBlock(const std::string& name, const Human& human, const Problem& p,
                    const ArousalField& field, const std::vector<double>& nodes, double bound,
                    double margin, int first_excess = -1)
      : ConstraintBlock(
            name, Eigen::VectorXd::Constant(static_cast<Eigen::Index>(nodes.size()), -kInfinity),
            Eigen::VectorXd::Constant(static_cast<Eigen::Index>(nodes.size()), -margin)),
        human_(human),
        problem_(p),
        field_(field),
        bound_(bound),
        first_excess_(first_excess),
        nodes_(Eigen::Map<const Eigen::VectorXd>(nodes.data(),
                                                 static_cast<Eigen::Index>(nodes.size()))) {
    const Eigen::VectorXd& s = nodes_;
    values_ = bernstein::value_matrix(p.degree, s);
    derivatives_ =
        bernstein::value_matrix(p.degree - 1, s) * bernstein::derivative_matrix(p.degree);
  }

  void values(const Point& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    const NodeStates states = node_states({values_, derivatives_}, x);
    for (Eigen::Index j = 0; j < out.size(); ++j)
      out(j) = field_.value(head(x, j), world_position(states, j), relative_velocity(x, states, j),
                            human_.yaw_rad) -
               bound_ - excess(x, j);
  }
  void jacobian(const Point& x, const JacobianSink& sink) const override {
    const NodeStates states = node_states({values_, derivatives_}, x);
    emit(x, states, &node_derivatives(x, states), sink);
  }
  // The same entries without the model's derivatives (the formulation's structure).
  void structure(const Point& x, const JacobianSink& sink) const override {
    emit(x, node_states({values_, derivatives_}, x), nullptr, sink);
  }
  // The excess variables enter linearly: the Hessian is f's alone.
  void add_hessian(const Point& x, const Eigen::Ref<const Eigen::VectorXd>& weights,
                   Eigen::MatrixXd& hessian) const override {
    const NodeStates states = node_states({values_, derivatives_}, x);
    const std::vector<ArousalDerivatives>& f = node_derivatives(x, states);
    const int d = problem_.dimension;
    Eigen::MatrixXd g(values_.rows(), 2 * d);
    std::vector<PlanarMatrix> h;
    h.reserve(static_cast<std::size_t>(values_.rows()));
    for (Eigen::Index j = 0; j < values_.rows(); ++j) {
      const ArousalDerivatives& fj = f[static_cast<std::size_t>(j)];
      g.row(j) = weights(j) * planar(fj.gradient, d).transpose();
      h.push_back(weights(j) * planar(fj.hessian, d));
    }
    if (!human_.moves()) {
      add_chain_rule({values_, derivatives_}, x.duration_s, states.velocities, g, h, hessian);
      return;
    }
    const HeadRates rates = head_rates(x);
    add_chain_rule({values_, derivatives_}, x.duration_s, states.velocities, g, h, hessian, &rates);
  }

 private:
  // The Jacobian's entries: by f's derivatives at the nodes, or zeros without them.
  void emit(const Point& x, const NodeStates& states, const std::vector<ArousalDerivatives>* f,
            const JacobianSink& sink) const {
    const int d = problem_.dimension, points = problem_.degree + 1;
    for (Eigen::Index j = 0; j < values_.rows(); ++j) {
      const PlanarVector g = f != nullptr ? planar((*f)[static_cast<std::size_t>(j)].gradient, d)
                                          : PlanarVector::Zero(2 * d);
      for (int k = 0; k < points; ++k)
        for (int a = 0; a < d; ++a)
          sink(static_cast<int>(j), column(k, a, d),
               values_(j, k) * g(a) + derivatives_(j, k) * g(d + a) / x.duration_s);
      // t_f moves the velocity (v = D P / t_f) and a moving head (h(s_j t_f), h'(s_j t_f)).
      double head_rate = 0.0;  // g_p . h' + g_v . h''
      if (human_.moves()) {
        const double t = nodes_(j) * x.duration_s;
        const Eigen::Vector3d u = human_.velocity_at(t), w = human_.head_derivative(2, t);
        for (int a = 0; a < d; ++a) head_rate += g(a) * u(a) + g(d + a) * w(a);
      }
      sink(static_cast<int>(j), points * d,
           -g.tail(d).dot(states.velocities.row(j).transpose()) / x.duration_s -
               head_rate * nodes_(j));
      if (first_excess_ >= 0)  // the excess variables' columns follow t_f's
        sink(static_cast<int>(j), points * d + 1 + first_excess_ + static_cast<int>(j), -1.0);
    }
  }
  Eigen::Vector3d world_position(const NodeStates& states, Eigen::Index j) const {
    return to_world(problem_, states.positions.row(j).transpose(), false);
  }
  // The robot's velocity relative to the head's: the features' velocity.
  Eigen::Vector3d relative_velocity(const Point& x, const NodeStates& states,
                                    Eigen::Index j) const {
    return to_world(problem_, states.velocities.row(j).transpose(), true) -
           human_.velocity_at(nodes_(j) * x.duration_s);
  }
  Eigen::Vector3d head(const Point& x, Eigen::Index j) const {
    return human_.head_at(nodes_(j) * x.duration_s);
  }
  // The head's rates of add_chain_rule per node, in the planning space's axes.
  HeadRates head_rates(const Point& x) const {
    const int d = problem_.dimension;
    const Eigen::Index m = nodes_.size();
    HeadRates r{Eigen::MatrixXd(m, d), Eigen::MatrixXd(m, d), Eigen::MatrixXd(m, d),
                Eigen::MatrixXd(m, d)};
    for (Eigen::Index j = 0; j < m; ++j) {
      const double s = nodes_(j), t = s * x.duration_s;
      const Eigen::Vector3d acceleration = human_.head_derivative(2, t);
      r.position.row(j) = -s * human_.head_derivative(1, t).head(d).transpose();
      r.velocity.row(j) = -s * acceleration.head(d).transpose();
      r.position2.row(j) = -s * s * acceleration.head(d).transpose();
      r.velocity2.row(j) = -s * s * human_.head_derivative(3, t).head(d).transpose();
    }
    return r;
  }
  // f's derivatives at the nodes, kept for the last point: Ipopt asks for the Jacobian and
  // then the Hessian at the same point, and the derivatives are most of the cost of either.
  const std::vector<ArousalDerivatives>& node_derivatives(const Point& x,
                                                          const NodeStates& states) const {
    if (cache_.derivatives.empty() || cache_.duration_s != x.duration_s ||
        cache_.control_points != x.control_points) {
      cache_.control_points = x.control_points;
      cache_.duration_s = x.duration_s;
      cache_.derivatives.clear();
      for (Eigen::Index j = 0; j < values_.rows(); ++j)
        cache_.derivatives.push_back(field_.derivatives(head(x, j), world_position(states, j),
                                                        relative_velocity(x, states, j),
                                                        human_.yaw_rad));
    }
    return cache_.derivatives;
  }
  double excess(const Point& x, Eigen::Index j) const {
    return first_excess_ < 0 ? 0.0 : (*x.excess)(first_excess_ + j);
  }

  Human human_;
  const Problem& problem_;
  const ArousalField& field_;
  double bound_;
  int first_excess_;
  Eigen::VectorXd nodes_;  // normalised times s_j
  Eigen::MatrixXd values_, derivatives_;
  struct Cache {
    Eigen::MatrixXd control_points;
    double duration_s = 0.0;
    std::vector<ArousalDerivatives> derivatives;
  };
  mutable Cache cache_;  // a solve runs on one thread (see node_derivatives)
};

}  // namespace

std::unique_ptr<ConstraintBlock> make_arousal_nodes(const std::string& name, const Human& human,
                                                    const Problem& p, const ArousalField& field,
                                                    const std::vector<double>& nodes, double bound,
                                                    double margin, int first_excess) {
  return std::make_unique<ArousalNodesBlock>(name, human, p, field, nodes, bound, margin,
                                             first_excess);
}

}  // namespace saferoute::plan::blocks
