// An arousal model as hmm-fit writes it and arousal-eval and path-plan read it: the
// paper's HMM, or its baseline, the i.i.d. Gaussian noise model (the HMM's special case
// p(z_n = attentive) = 1, i.e. least squares).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/json.hpp"
#include "model/basis.hpp"
#include "model/hmm.hpp"

namespace saferoute::model {

enum class ModelKind { hmm, gaussian };

struct FitReport {
  double log_likelihood = 0.0;  // training log-likelihood of the final parameters
  std::vector<double> trace;    // after initialisation, then after each EM iteration
  int iterations = 0;
  bool converged = false;
  std::size_t samples = 0;
  std::size_t subjects = 0;
  std::vector<double> restart_log_likelihoods;
  std::vector<std::string> notes;  // variance floors that bound, dropped directions, ...
};

struct ArousalModel {
  ModelKind kind = ModelKind::hmm;
  int degree = 3;
  Standardisation standardisation;
  HmmParameters parameters;  // gaussian: beta and sigma only
  FitReport fit;
  std::uint64_t seed = 1;
  io::Json options = io::Json::object();

  PolynomialBasis basis() const { return PolynomialBasis(features::kFeatureCount, degree); }
  std::size_t components() const { return parameters.mixture.size(); }
  // f_beta(x) for one raw feature vector.
  double predict(const features::FeatureVector<double>& x) const;
};

// Free parameters after the constraints: beta (terms) + sigma, and for the HMM also pi (1),
// A (2: each row sums to 1), the mixture weights (K - 1), means (K) and s.d.s (K). The
// HMM has 3K + 2 more than the baseline: 8 for K = 2 (the paper states r = 10).
std::size_t free_parameters(ModelKind kind, std::size_t terms, std::size_t components);

const char* kind_name(ModelKind kind);

}  // namespace saferoute::model
