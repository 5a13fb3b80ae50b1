#include "plan/trajectory.hpp"

#include <algorithm>

namespace saferoute::plan {

bernstein::Points Trajectory::velocity_points() const {
  return bernstein::derivative_matrix(degree()) * control_points / duration_s;
}

bernstein::Points Trajectory::acceleration_points() const {
  return bernstein::derivative_matrix(degree() - 1) * velocity_points() / duration_s;
}

StateEvaluator::StateEvaluator(const Trajectory& t, bool with_acceleration)
    : trajectory_(t), velocity_(t.velocity_points()) {
  if (with_acceleration) acceleration_ = t.acceleration_points();
}

// By the basis, not de Casteljau: the refinement's kinks and peaks and the dense penalty
// evaluate thousands of states per solve, and de Casteljau's copy and O(N^2) work was a
// tenth of the planner's time on the sample problem (measured).
State StateEvaluator::at(double s) const {
  s = std::clamp(s, 0.0, 1.0);
  State state{bernstein::evaluate_by_basis(trajectory_.control_points, s),
              bernstein::evaluate_by_basis(velocity_, s),
              {},
              s * trajectory_.duration_s};
  if (acceleration_.size() > 0) state.acceleration = bernstein::evaluate_by_basis(acceleration_, s);
  return state;
}

std::vector<State> sample_uniformly(const Trajectory& t, int count) {
  const StateEvaluator states_of(t, true);
  std::vector<State> states;
  for (int i = 0; i < count; ++i)
    states.push_back(states_of.at(static_cast<double>(i) / (count - 1)));
  return states;
}

}  // namespace saferoute::plan
