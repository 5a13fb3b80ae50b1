#include "model/model.hpp"

namespace saferoute::model {

double ArousalModel::predict(const features::FeatureVector<double>& x) const {
  const PolynomialBasis b = basis();
  const auto z = standardisation.apply(x.data());
  Eigen::VectorXd phi(static_cast<Eigen::Index>(b.size()));
  b.evaluate(z.data(), phi.data());
  return parameters.beta.dot(phi);
}

std::size_t free_parameters(ModelKind kind, std::size_t terms, std::size_t components) {
  const std::size_t regression = terms + 1;
  if (kind == ModelKind::gaussian) return regression;
  return regression + 1 + 2 + (components - 1) + 2 * components;
}

const char* kind_name(ModelKind kind) {
  return kind == ModelKind::hmm ? "hmm" : "gaussian";
}

}  // namespace saferoute::model
