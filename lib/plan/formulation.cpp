#include "plan/formulation.hpp"

#include <cmath>
#include <limits>

#include "io/error.hpp"
#include "plan/blocks/blocks.hpp"
#include "plan/blocks/node_chain_rule.hpp"

namespace saferoute::plan {

using blocks::kInfinity;

PieceBreaks breaks_of(const Discretisation& d) {
  return {d.clearance_breaks, d.speed_breaks, d.acceleration_breaks};
}

void set_breaks(Discretisation& d, const PieceBreaks& breaks) {
  d.clearance_breaks = breaks.clearance;
  d.speed_breaks = breaks.speed;
  d.acceleration_breaks = breaks.acceleration;
}

std::vector<double> uniform_breaks(int pieces) {
  std::vector<double> breaks;
  for (int i = 0; i <= pieces; ++i) breaks.push_back(static_cast<double>(i) / pieces);
  return breaks;
}

double straight_line_time(const Problem& p, double length_m) {
  if (!(length_m > 0.0)) return 1.0;
  if (!p.max_acceleration_mps2) return length_m / *p.max_speed_mps;
  const double a = *p.max_acceleration_mps2;
  if (p.max_speed_mps && length_m >= *p.max_speed_mps * *p.max_speed_mps / a)
    return length_m / *p.max_speed_mps + *p.max_speed_mps / a;
  return 2.0 * std::sqrt(length_m / a);
}

template <class Sink>
void Formulation::each_jacobian(const Eigen::VectorXd& x, Sink&& sink, bool structure_only) const {
  const Trajectory t = unpack(x);
  const Eigen::VectorXd excess = x.tail(excess_count());
  const Point point{t.control_points, t.duration_s, &excess};
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const int* position = position_.data() + block_offsets_[b];
    const JacobianSink imposed = [&](int row, int col, double v) {
      if (const int at = position[row]; at >= 0) sink(at, col, v);
    };
    if (structure_only)
      blocks_[b]->structure(point, imposed);
    else
      blocks_[b]->jacobian(point, imposed);
  }
}

Formulation::Formulation(const Problem& problem, const model::ArousalModel* model,
                         Discretisation discretisation)
    : Formulation(problem,
                  model != nullptr ? std::make_shared<const ArousalField>(*model) : nullptr,
                  std::move(discretisation)) {}

Formulation::Formulation(const Formulation& like, Discretisation discretisation)
    : Formulation(like.problem_, like.arousal_, std::move(discretisation)) {}

Formulation::Formulation(const Problem& problem, std::shared_ptr<const ArousalField> arousal,
                         Discretisation discretisation)
    : problem_(problem),
      discretisation_(std::move(discretisation)),
      arousal_(std::move(arousal)),
      degree_(problem.degree),
      dimension_(problem.dimension),
      variables_((problem.degree - 1) * problem.dimension + 1),
      reference_time_(
          straight_line_time(problem, (problem.goal.position - problem.start.position).norm())),
      length_scale_(std::max(1.0, (problem.goal.position - problem.start.position).norm())),
      origin_((problem.start.position + problem.goal.position) / 2.0) {
  if (!arousal_ && (problem.needs_model() || problem.max_arousal)) {
    io::fail_usage("the problem has humans and a penalty gamma > 0 or a cap: it needs a model");
  }
  Discretisation& d = discretisation_;
  if (d.penalty_rule.nodes.size() == 0) d.penalty_rule = composite_lgl({0.0, 1.0}, problem.nodes());
  if (d.clearance_breaks.empty()) d.clearance_breaks = uniform_breaks(problem.clearance_pieces);
  if (d.speed_breaks.empty()) d.speed_breaks = uniform_breaks(problem.derivative_pieces);
  if (d.acceleration_breaks.empty())
    d.acceleration_breaks = uniform_breaks(problem.derivative_pieces);
  const int n = degree_;
  node_values_ = bernstein::value_matrix(n, d.penalty_rule.nodes);
  node_derivatives_ =
      bernstein::value_matrix(n - 1, d.penalty_rule.nodes) * bernstein::derivative_matrix(n);
  if (arousal_ && problem.gamma > 0.0 && !problem.humans.empty())
    excess_per_human_ = static_cast<int>(d.penalty_rule.nodes.size());
  variables_ += excess_count();

  blocks_.push_back(blocks::make_boundary_velocity(problem_));
  if (problem.max_speed_mps) {
    blocks_.push_back(blocks::make_derivative_hull("speed", problem_, 1, *problem.max_speed_mps,
                                                   d.speed_breaks, reference_time_, d.margin));
  }
  if (problem.max_acceleration_mps2) {
    blocks_.push_back(
        blocks::make_derivative_hull("acceleration", problem_, 2, *problem.max_acceleration_mps2,
                                     d.acceleration_breaks, reference_time_, d.margin));
  }
  for (const KeepOut& k : keep_outs(problem)) {
    // Only zones that can constrain: a human below the plane by more than the clearance
    // cannot be reached.
    if (k.radius_m * k.radius_m > k.offset_m2)
      blocks_.push_back(blocks::make_clearance(k, problem_, d.margin, d.clearance_breaks));
  }
  const Eigen::VectorXd& rule = d.penalty_rule.nodes;
  first_excess_block_ = static_cast<int>(blocks_.size());
  for (int h = 0; h < static_cast<int>(problem.humans.size()) && excess_per_human_ > 0; ++h) {
    blocks_.push_back(blocks::make_arousal_nodes(
        "arousal excess human " + std::to_string(h + 1), problem.humans[h], problem_, *arousal_,
        std::vector<double>(rule.data(), rule.data() + rule.size()), problem.threshold, 0.0,
        h * excess_per_human_));
  }
  if (problem.max_arousal) {
    for (std::size_t h = 0; h < problem.humans.size(); ++h) {
      blocks_.push_back(blocks::make_arousal_nodes("arousal cap human " + std::to_string(h + 1),
                                                   problem.humans[h], problem_, *arousal_,
                                                   cap_nodes(), *problem.max_arousal, d.margin));
    }
  }
  for (const auto& block : blocks_) {
    block_offsets_.push_back(all_rows_);
    const auto selection = d.working_rows.find(block->name());
    for (int r = 0; r < block->rows(); ++r) {
      const bool imposed = selection == d.working_rows.end() ||
                           selection->second.at(static_cast<std::size_t>(r)) != 0;
      position_.push_back(imposed ? static_cast<int>(imposed_.size()) : -1);
      if (imposed) imposed_.push_back(all_rows_ + r);
    }
    all_rows_ += block->rows();
  }
  constraints_ = static_cast<int>(imposed_.size());
  each_jacobian(
      Eigen::VectorXd::Ones(variables_),
      [&](int row, int col, double) {
        const int variable = variable_of(col).first;
        if (variable >= 0) structure_.push_back({row, variable});
      },
      true);
  // The Hessian: every pair of the trajectory's variables (the cost and the constraints
  // couple them all), and each excess variable with itself and with t_f (the cost's
  // gamma t_f w_j e_j^2).
  for (int i = 0; i <= duration_index(); ++i)
    for (int j = 0; j <= i; ++j) hessian_structure_.push_back({i, j});
  for (int e = duration_index() + 1; e < variables_; ++e) {
    hessian_structure_.push_back({e, duration_index()});
    hessian_structure_.push_back({e, e});
  }
}

Formulation::~Formulation() = default;

std::vector<double> Formulation::cap_nodes() const {
  const Eigen::VectorXd& rule = discretisation_.penalty_rule.nodes;
  std::vector<double> nodes(rule.data(), rule.data() + rule.size());
  nodes.insert(nodes.end(), discretisation_.cap_peaks.begin(), discretisation_.cap_peaks.end());
  return nodes;
}

std::pair<const ConstraintBlock*, int> Formulation::locate(int row) const {
  for (std::size_t b = blocks_.size(); b-- > 0;) {
    if (row >= block_offsets_[b]) return {blocks_[b].get(), row - block_offsets_[b]};
  }
  return {nullptr, row};
}

std::string Formulation::row_name(int row) const {
  const auto [block, within] = locate(imposed_.at(static_cast<std::size_t>(row)));
  return block->name() + " " + std::to_string(within);
}

// The variable of control point k's axis, or -1 for the fixed start and goal.
int Formulation::index(int k, int axis) const {
  return k > 0 && k < degree_ ? (k - 1) * dimension_ + axis : -1;
}

Eigen::VectorXd Formulation::pack(const Trajectory& t) const {
  Eigen::VectorXd x(variables_);
  for (int k = 1; k < degree_; ++k)
    for (int a = 0; a < dimension_; ++a)
      x(index(k, a)) = (t.control_points(k, a) - origin_(a)) / length_scale_;
  x(duration_index()) = t.duration_s / reference_time_;
  x.tail(excess_count()) = node_excess(t);
  return x;
}

Trajectory Formulation::unpack(const Eigen::VectorXd& x) const {
  Trajectory t{bernstein::Points(degree_ + 1, dimension_), x(duration_index()) * reference_time_};
  t.control_points.row(0) = problem_.start.position.transpose();
  t.control_points.row(degree_) = problem_.goal.position.transpose();
  for (int k = 1; k < degree_; ++k)
    for (int a = 0; a < dimension_; ++a)
      t.control_points(k, a) = origin_(a) + length_scale_ * x(index(k, a));
  return t;
}

void Formulation::variable_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  // The excess variables are free: e >= f - b_a and the cost keep them at max(0, f - b_a).
  lower = Eigen::VectorXd::Constant(variables_, -kInfinity);
  upper = Eigen::VectorXd::Constant(variables_, kInfinity);
  for (int k = 1; k < degree_; ++k) {
    for (int a = 0; a < dimension_; ++a) {
      lower(index(k, a)) = (problem_.region.min(a) - origin_(a)) / length_scale_;
      upper(index(k, a)) = (problem_.region.max(a) - origin_(a)) / length_scale_;
    }
  }
  // t_f > 0; the bounds are far from any optimum and keep the scaled constraints finite.
  lower(duration_index()) = 1e-3;
  upper(duration_index()) = 1e3;
  // A tracked person's head is known until their track ends: the flight must end by then.
  for (const Human& h : problem_.humans)
    if (h.track)
      upper(duration_index()) =
          std::min(upper(duration_index()), h.track->duration_s() / reference_time_);
}

std::pair<int, double> Formulation::variable_of(int column) const {
  const int tf_column = (degree_ + 1) * dimension_;
  if (column < tf_column) return {index(column / dimension_, column % dimension_), length_scale_};
  if (column == tf_column) return {duration_index(), reference_time_};
  return {duration_index() + column - tf_column, 1.0};
}

void Formulation::all_constraint_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  lower.resize(all_rows_);
  upper.resize(all_rows_);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    lower.segment(block_offsets_[b], blocks_[b]->rows()) = blocks_[b]->lower();
    upper.segment(block_offsets_[b], blocks_[b]->rows()) = blocks_[b]->upper();
  }
}

void Formulation::constraint_bounds(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  Eigen::VectorXd all_lower, all_upper;
  all_constraint_bounds(all_lower, all_upper);
  lower = all_lower(imposed_);
  upper = all_upper(imposed_);
}

Eigen::MatrixXd Formulation::scaled_hessian(const Eigen::MatrixXd& physical) const {
  // Variable i is physical unknown dimension + i (the interior control points follow P_0),
  // scaled by L; t_f follows them, scaled by T; the excess variables never enter a block's
  // Hessian.
  const int interior = duration_index();
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(variables_, variables_);
  const Eigen::Index tf = (degree_ + 1) * dimension_;
  h.topLeftCorner(interior, interior) =
      physical.block(dimension_, dimension_, interior, interior) * (length_scale_ * length_scale_);
  h.col(interior).head(interior) =
      physical.col(tf).segment(dimension_, interior) * (length_scale_ * reference_time_);
  h.row(interior).head(interior) = h.col(interior).head(interior).transpose();
  h(interior, interior) = physical(tf, tf) * reference_time_ * reference_time_;
  return h;
}

Eigen::VectorXd Formulation::node_excess(const Trajectory& t) const {
  Eigen::VectorXd excess(excess_count());
  if (excess_count() == 0) return excess;
  const blocks::NodeStates states =
      blocks::node_states({node_values_, node_derivatives_}, {t.control_points, t.duration_s});
  const Eigen::Index m = excess_per_human_;
  for (Eigen::Index j = 0; j < m; ++j) {
    const State at_node{states.positions.row(j).transpose(),
                        states.velocities.row(j).transpose(),
                        {},
                        discretisation_.penalty_rule.nodes(j) * t.duration_s};
    for (std::size_t h = 0; h < problem_.humans.size(); ++h)
      excess(static_cast<Eigen::Index>(h) * m + j) =
          std::max(0.0, predicted_arousal(problem_.humans[h], at_node) - problem_.threshold);
  }
  return excess;
}

// J = t_f + gamma t_f S, S = sum_h sum_j w_j e_hj^2; in the scaled variables tau = t_f / T
// and e: dJ/dtau = T (1 + gamma S), dJ/de_hj = 2 gamma t_f w_j e_hj.
Cost Formulation::cost(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const double tf = x(duration_index()) * reference_time_, gamma = problem_.gamma;
  const Eigen::VectorXd excess = x.tail(excess_count());
  const Eigen::VectorXd& w = discretisation_.penalty_rule.weights;
  double sum = 0.0;
  for (Eigen::Index k = 0; k < excess.size(); ++k)
    sum += w(k % excess_per_human_) * excess(k) * excess(k);
  Cost c{tf, tf, gamma * tf * sum};
  c.total += c.penalty;
  if (gradient != nullptr) {
    *gradient = Eigen::VectorXd::Zero(variables_);
    (*gradient)(duration_index()) = reference_time_ * (1.0 + gamma * sum);
    for (Eigen::Index k = 0; k < excess.size(); ++k)
      (*gradient)(duration_index() + 1 + k) =
          2.0 * gamma * tf * w(k % excess_per_human_) * excess(k);
  }
  return c;
}

// d2J/de_hj^2 = 2 gamma t_f w_j, d2J/dtau de_hj = 2 gamma T w_j e_hj, d2J/dtau^2 = 0.
void Formulation::add_cost_hessian(const Eigen::VectorXd& x, double sigma,
                                   Eigen::MatrixXd& h) const {
  const double tf = x(duration_index()) * reference_time_, gamma = problem_.gamma;
  const Eigen::VectorXd& w = discretisation_.penalty_rule.weights;
  for (int k = 0; k < excess_count(); ++k) {
    const int e = duration_index() + 1 + k;
    const double wk = w(k % excess_per_human_);
    h(e, e) += sigma * 2.0 * gamma * tf * wk;
    const double mixed = sigma * 2.0 * gamma * reference_time_ * wk * x(e);
    h(e, duration_index()) += mixed;
    h(duration_index(), e) += mixed;
  }
}

Eigen::MatrixXd Formulation::cost_hessian(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(variables_, variables_);
  add_cost_hessian(x, 1.0, h);
  return h;
}

double Formulation::predicted_arousal(const Human& h, const State& state) const {
  return arousal_seen_by(*arousal_, h, state.t_s, to_world(problem_, state.position, false),
                         to_world(problem_, state.velocity, true));
}

double Formulation::support_ratio(const Human& h, const State& state) const {
  return arousal_->support_ratio(
      h.head_at(state.t_s), to_world(problem_, state.position, false),
      to_world(problem_, state.velocity, true) - h.velocity_at(state.t_s), h.yaw_rad);
}
double Formulation::predicted_arousal(const Human& h, const StateEvaluator& t, double s) const {
  return predicted_arousal(h, t.at(s));
}

double Formulation::penalty_integrand(const StateEvaluator& t, double s) const {
  const State state = t.at(s);
  double sum = 0.0;
  for (const Human& h : problem_.humans) {
    const double excess = predicted_arousal(h, state) - problem_.threshold;
    if (excess > 0.0) sum += excess * excess;
  }
  return sum;
}

double Formulation::dense_penalty(const Trajectory& t) const {
  const StateEvaluator states(t);
  const auto integrand = [&](double s) { return penalty_integrand(states, s); };
  return problem_.gamma * t.duration_s *
         gauss_kronrod(integrand, 0.0, 1.0, kDensePenaltyRule).value;
}

Eigen::VectorXd Formulation::all_constraint_values(const Eigen::VectorXd& x) const {
  const Trajectory t = unpack(x);
  const Eigen::VectorXd excess = x.tail(excess_count());
  Eigen::VectorXd values(all_rows_);
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    blocks_[b]->values({t.control_points, t.duration_s, &excess},
                       values.segment(block_offsets_[b], blocks_[b]->rows()));
  return values;
}

Eigen::VectorXd Formulation::constraint_values(const Eigen::VectorXd& x) const {
  return all_constraint_values(x)(imposed_);
}

Eigen::VectorXd Formulation::jacobian_values(const Eigen::VectorXd& x) const {
  Eigen::VectorXd values(static_cast<Eigen::Index>(structure_.size()));
  Eigen::Index next = 0;
  each_jacobian(x, [&](int, int col, double v) {
    const auto [variable, scale] = variable_of(col);
    if (variable >= 0) values(next++) = v * scale;
  });
  return values;
}

Eigen::MatrixXd Formulation::lagrangian_hessian(const Eigen::VectorXd& x, double sigma,
                                                const Eigen::VectorXd& lambda) const {
  const Trajectory t = unpack(x);
  const Eigen::VectorXd excess = x.tail(excess_count());
  const Eigen::Index unknowns = (degree_ + 1) * dimension_ + 1;
  Eigen::MatrixXd physical = Eigen::MatrixXd::Zero(unknowns, unknowns);
  Eigen::VectorXd all_lambda = Eigen::VectorXd::Zero(all_rows_);
  all_lambda(imposed_) = lambda;
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    blocks_[b]->add_hessian({t.control_points, t.duration_s, &excess},
                            all_lambda.segment(block_offsets_[b], blocks_[b]->rows()), physical);
  Eigen::MatrixXd h = scaled_hessian(physical);
  if (sigma != 0.0) add_cost_hessian(x, sigma, h);
  return h;
}

Duals Formulation::duals(const Eigen::VectorXd& lambda, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper) const {
  Duals d;
  Eigen::VectorXd all = Eigen::VectorXd::Zero(all_rows_);
  all(imposed_) = lambda;
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    d.rows[blocks_[b]->name()] = all.segment(block_offsets_[b], blocks_[b]->rows());
  d.lower = lower.head(duration_index() + 1);
  d.upper = upper.head(duration_index() + 1);
  return d;
}

void Formulation::multipliers(const Duals& duals, const Eigen::VectorXd& x, Eigen::VectorXd& lambda,
                              Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  Eigen::VectorXd all = Eigen::VectorXd::Zero(all_rows_);
  const double tf = x(duration_index()) * reference_time_;
  const Eigen::VectorXd& w = discretisation_.penalty_rule.weights;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    auto segment = all.segment(block_offsets_[b], blocks_[b]->rows());
    const auto known = duals.rows.find(blocks_[b]->name());
    if (known != duals.rows.end() && known->second.size() == segment.size())
      segment = known->second;
  }
  // The excess rows, one block per human, in the order of the excess variables.
  for (int k = 0; k < excess_count(); ++k) {
    const int b = first_excess_block_ + k / excess_per_human_, j = k % excess_per_human_;
    all(block_offsets_[b] + j) =
        2.0 * problem_.gamma * tf * w(j) * x(duration_index() + 1 + k) / reference_time_;
  }
  lambda = all(imposed_);
  lower = Eigen::VectorXd::Zero(variables_);
  upper = Eigen::VectorXd::Zero(variables_);
  if (duals.lower.size() == duration_index() + 1) {
    lower.head(duration_index() + 1) = duals.lower;
    upper.head(duration_index() + 1) = duals.upper;
  }
}

Eigen::VectorXd Formulation::hessian_values(const Eigen::VectorXd& x, double sigma,
                                            const Eigen::VectorXd& lambda) const {
  const Eigen::MatrixXd h = lagrangian_hessian(x, sigma, lambda);
  Eigen::VectorXd values(static_cast<Eigen::Index>(hessian_structure_.size()));
  for (std::size_t k = 0; k < hessian_structure_.size(); ++k)
    values(static_cast<Eigen::Index>(k)) =
        h(hessian_structure_[k].row, hessian_structure_[k].column);
  return values;
}

}  // namespace saferoute::plan
