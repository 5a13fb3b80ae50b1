#include "model/hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace saferoute::model {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
const double kLogSqrt2Pi = 0.5 * std::log(2.0 * std::numbers::pi);

double safe_log(double p) {
  return p > 0.0 ? std::log(p) : kNegInf;
}

}  // namespace

double log_normal_density(double y, double mean, double sd) {
  const double u = (y - mean) / sd;
  return -0.5 * u * u - std::log(sd) - kLogSqrt2Pi;
}

EmissionModel::EmissionModel(const HmmParameters& p)
    : attentive_const_(-std::log(p.sigma) - kLogSqrt2Pi), inv_sigma_(1.0 / p.sigma) {
  for (const MixtureComponent& c : p.mixture) {
    const_.push_back(safe_log(c.weight) - std::log(c.sd) - kLogSqrt2Pi);
    inv_sd_.push_back(1.0 / c.sd);
    mean_.push_back(c.mean);
  }
}

double EmissionModel::log_distracted(double y, std::span<double> responsibilities) const {
  const std::size_t k = const_.size();
  if (k == 0) return kNegInf;
  double terms[16];
  std::vector<double> heap;
  double* t = terms;
  if (k > 16) {
    heap.resize(k);
    t = heap.data();
  }
  double top = kNegInf;
  for (std::size_t j = 0; j < k; ++j) {
    const double u = (y - mean_[j]) * inv_sd_[j];
    t[j] = const_[j] - 0.5 * u * u;
    top = std::max(top, t[j]);
  }
  if (top == kNegInf) return kNegInf;
  double sum = 0.0;
  for (std::size_t j = 0; j < k; ++j) {
    t[j] = std::exp(t[j] - top);
    sum += t[j];
  }
  for (std::size_t j = 0; j < responsibilities.size(); ++j) responsibilities[j] = t[j] / sum;
  return top + std::log(sum);
}

ForwardFilter::Step ForwardFilter::step(double log_attentive, double log_distracted) {
  // The emission likelihoods scaled by their larger one, so that one of them is 1.
  const double top = std::max(log_attentive, log_distracted);
  Step s{{std::exp(log_attentive - top),
          log_distracted == kNegInf ? 0.0 : std::exp(log_distracted - top)},
         0.0};
  double a0, a1;
  if (!started_) {
    a0 = p_->initial[0] * s.emission[0];
    a1 = p_->initial[1] * s.emission[1];
    started_ = true;
  } else {
    a0 = (alpha_[0] * p_->transition[0][0] + alpha_[1] * p_->transition[1][0]) * s.emission[0];
    a1 = (alpha_[0] * p_->transition[0][1] + alpha_[1] * p_->transition[1][1]) * s.emission[1];
  }
  s.scale = a0 + a1;
  alpha_ = {a0 / s.scale, a1 / s.scale};
  log_likelihood_ += std::log(s.scale) + top;
  return s;
}

double forward_backward(const Emissions& e, const HmmParameters& p, std::span<double> p_attentive,
                        Matrix2& transitions) {
  const std::size_t n = e.size();
  // Scaled forward pass: alpha_n normalised to sum 1; c_n the normaliser of step n.
  std::vector<std::array<double, 2>> alpha(n), b(n);
  std::vector<double> scale(n);
  ForwardFilter forward(p);
  for (std::size_t t = 0; t < n; ++t) {
    const ForwardFilter::Step step = forward.step(e.attentive[t], e.distracted[t]);
    b[t] = step.emission;
    scale[t] = step.scale;
    alpha[t] = forward.alpha();
  }
  const double log_likelihood = forward.log_likelihood();
  // Scaled backward pass, with the posteriors and expected transitions.
  std::array<double, 2> beta{1.0, 1.0};
  p_attentive[n - 1] = alpha[n - 1][0];
  for (std::size_t t = n - 1; t-- > 0;) {
    const double w0 = b[t + 1][0] * beta[0] / scale[t + 1];
    const double w1 = b[t + 1][1] * beta[1] / scale[t + 1];
    for (std::size_t i = 0; i < 2; ++i) {
      transitions[i][0] += alpha[t][i] * p.transition[i][0] * w0;
      transitions[i][1] += alpha[t][i] * p.transition[i][1] * w1;
    }
    beta = {p.transition[0][0] * w0 + p.transition[0][1] * w1,
            p.transition[1][0] * w0 + p.transition[1][1] * w1};
    const double g0 = alpha[t][0] * beta[0], g1 = alpha[t][1] * beta[1];
    p_attentive[t] = g0 / (g0 + g1);  // = g0 exactly up to rounding; renormalised for safety
  }
  return log_likelihood;
}

double forward_log_likelihood(const Emissions& e, const HmmParameters& p) {
  ForwardFilter forward(p);
  for (std::size_t t = 0; t < e.size(); ++t) forward.step(e.attentive[t], e.distracted[t]);
  return forward.log_likelihood();
}

std::vector<std::uint8_t> viterbi(const Emissions& e, const HmmParameters& p) {
  const std::size_t n = e.size();
  const double log_a[2][2] = {{safe_log(p.transition[0][0]), safe_log(p.transition[0][1])},
                              {safe_log(p.transition[1][0]), safe_log(p.transition[1][1])}};
  std::vector<std::array<std::uint8_t, 2>> from(n);
  double d0 = safe_log(p.initial[0]) + e.attentive[0];
  double d1 = safe_log(p.initial[1]) + e.distracted[0];
  for (std::size_t t = 1; t < n; ++t) {
    const double to0_from0 = d0 + log_a[0][0], to0_from1 = d1 + log_a[1][0];
    const double to1_from0 = d0 + log_a[0][1], to1_from1 = d1 + log_a[1][1];
    from[t] = {static_cast<std::uint8_t>(to0_from1 > to0_from0),
               static_cast<std::uint8_t>(to1_from1 > to1_from0)};
    d0 = std::max(to0_from0, to0_from1) + e.attentive[t];
    d1 = std::max(to1_from0, to1_from1) + e.distracted[t];
  }
  std::vector<std::uint8_t> state(n);
  std::size_t s = d1 > d0 ? kDistracted : kAttentive;
  for (std::size_t t = n; t-- > 0;) {
    state[t] = s == kAttentive ? 1 : 0;
    if (t > 0) s = from[t][s];
  }
  return state;
}

}  // namespace saferoute::model
