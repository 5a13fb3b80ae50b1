#include "plan/trajectory.hpp"

#include <algorithm>

namespace saferoute::plan {

bernstein::Points Trajectory::velocity_points() const {
  return bernstein::derivative_matrix(degree()) * control_points / duration_s;
}

bernstein::Points Trajectory::acceleration_points() const {
  return bernstein::derivative_matrix(degree() - 1) * velocity_points() / duration_s;
}

namespace {

State evaluate_at(const Trajectory& t, const bernstein::Points& velocity,
                  const bernstein::Points& acceleration, double s) {
  return {bernstein::evaluate(t.control_points, s).transpose(),
          bernstein::evaluate(velocity, s).transpose(),
          bernstein::evaluate(acceleration, s).transpose()};
}

}  // namespace

StateEvaluator::StateEvaluator(const Trajectory& t)
    : trajectory_(t), velocity_(t.velocity_points()), acceleration_(t.acceleration_points()) {}

State StateEvaluator::at(double s) const {
  return evaluate_at(trajectory_, velocity_, acceleration_, std::clamp(s, 0.0, 1.0));
}

std::vector<State> sample_uniformly(const Trajectory& t, int count) {
  const StateEvaluator states_of(t);
  std::vector<State> states;
  for (int i = 0; i < count; ++i)
    states.push_back(states_of.at(static_cast<double>(i) / (count - 1)));
  return states;
}

}  // namespace saferoute::plan
