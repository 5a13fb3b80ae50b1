// Evaluating fitted models on (held-out) subjects: log-likelihood, predictions, attention
// decoding, regression quality, the likelihood-ratio test; subject splits and subject-wise
// cross-validation (the paper's protocol: train on some subjects, test on the others).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "model/dataset.hpp"
#include "model/em.hpp"
#include "model/model.hpp"

namespace saferoute::model {

struct Evaluation {
  double log_likelihood = 0.0;          // forward algorithm (HMM) or Gaussian density (baseline)
  Eigen::VectorXd yhat;                 // f_beta(x)
  Eigen::VectorXd p_attentive;          // smoothed posterior (1 for the baseline)
  std::vector<std::uint8_t> attentive;  // Viterbi path (all 1 for the baseline)
};

Evaluation evaluate(const ArousalModel& model, const Dataset& data, int threads = 0);

struct RegressionQuality {
  double mse = 0.0;
  // 1 - SS_res / SS_tot, SS_tot about the mean of the same samples; undefined (written as
  // an empty cell) when the target is constant.
  std::optional<double> r2;
  std::size_t samples = 0;
};
// Over the samples with mask[i] != 0, or all of them for an empty mask.
RegressionQuality regression_quality(const Eigen::VectorXd& y, const Eigen::VectorXd& yhat,
                                     const std::vector<std::uint8_t>& mask = {});

// P(X >= statistic) for X ~ chi-square(dof); 1 for statistic <= 0.
double chi_square_survival(double statistic, double dof);

struct SubjectSplit {
  std::vector<std::string> train, test;
};
// A seeded random partition (independent of the input order): `test_count` test subjects.
SubjectSplit split_subjects(std::vector<std::string> ids, std::size_t test_count,
                            std::uint64_t seed);
// Subject-wise folds: fold f's test subjects (sizes differ by at most one).
std::vector<std::vector<std::string>> subject_folds(std::vector<std::string> ids, std::size_t folds,
                                                    std::uint64_t seed);

struct FoldResult {
  std::size_t fold = 0;
  std::size_t test_subjects = 0;
  std::size_t test_samples = 0;
  double train_log_likelihood = 0.0;
  double test_log_likelihood = 0.0;
};
// Fits on all folds but one and evaluates on it, for each fold.
std::vector<FoldResult> cross_validate(const Dataset& data, const FitOptions& options,
                                       std::size_t folds, std::uint64_t seed);
std::string cross_validation_csv(const std::vector<FoldResult>& folds);

// The choice of K and the ridge by subject-wise cross-validation: every pair of the grids
// on the same folds, each with its total test log-likelihood.
struct GridPoint {
  int components = 0;
  double ridge = 0.0;
  double test_log_likelihood = 0.0;
  std::size_t test_samples = 0;
};
std::vector<GridPoint> cross_validate_grid(const Dataset& data, const FitOptions& options,
                                           std::size_t folds, std::uint64_t seed,
                                           const std::vector<int>& components,
                                           const std::vector<double>& ridges);
// components, ridge, test_log_likelihood, per sample; a comment line names the best.
std::string grid_csv(const std::vector<GridPoint>& grid);

struct NamedModel {
  std::string name;
  ArousalModel model;
};
// One row per model: model, kind, components, free_parameters, train and test
// log-likelihood, test samples, per-sample test log-likelihood, MSE and R^2 (all samples
// and the samples an HMM decodes as attentive), and lambda = 2 (LL - LL_first), its
// degrees of freedom and chi-square p-value against the first model.
std::string comparison_csv(const std::vector<NamedModel>& models,
                           const std::vector<Evaluation>& evals, const Dataset& data);
// Per sample: subject, t_s, y, then per model yhat_<name>, and for HMMs p_attentive_<name>
// and attentive_<name> (Viterbi).
std::string predictions_csv(const std::vector<NamedModel>& models,
                            const std::vector<Evaluation>& evals, const Dataset& data);
// Per sample: subject, t_s and the posterior probability of attention of a fit.
std::string posteriors_csv(const Dataset& data, const Eigen::VectorXd& p_attentive);

}  // namespace saferoute::model
