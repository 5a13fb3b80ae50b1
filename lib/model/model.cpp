#include "model/model.hpp"

namespace saferoute::model {

SimulatorResponse SimulatorResponse::for_participant(const std::string& id) const {
  SimulatorResponse own = *this;
  for (const ParticipantResponse& p : participants) {
    if (p.id != id) continue;
    own.offset = p.offset_uS_per_s / p.y_scale_uS_per_s;
    own.gain = p.gain_uS_per_s / p.y_scale_uS_per_s;
  }
  return own;
}

double ArousalModel::predict(const features::FeatureVector<double>& x) const {
  const PolynomialBasis b = basis();
  Eigen::VectorXd phi(static_cast<Eigen::Index>(b.size()));
  return predict(x, b, phi);
}

double ArousalModel::predict(const features::FeatureVector<double>& x, const PolynomialBasis& b,
                             Eigen::VectorXd& phi) const {
  if (kind == ModelKind::simulator_response)
    return response.at(x[features::kD], x[features::kDdot]);
  const auto z = standardisation.apply(x.data());
  b.evaluate(z.data(), phi.data());
  return bounded_prediction(parameters.beta.dot(phi)).value;
}

std::size_t free_parameters(ModelKind kind, std::size_t terms, std::size_t components) {
  if (kind == ModelKind::simulator_response) return 0;
  const std::size_t regression = terms + 1;
  if (kind == ModelKind::gaussian) return regression;
  return regression + 1 + 2 + (components - 1) + 2 * components;
}

const char* kind_name(ModelKind kind) {
  switch (kind) {
    case ModelKind::hmm:
      return "hmm";
    case ModelKind::gaussian:
      return "gaussian";
    case ModelKind::simulator_response:
      break;
  }
  return "simulator-response";
}

}  // namespace saferoute::model
