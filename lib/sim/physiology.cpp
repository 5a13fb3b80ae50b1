#include "sim/physiology.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace saferoute::sim {

std::vector<std::uint8_t> simulate_attention(std::size_t n, double dt_s,
                                             const AttentionParameters& p, Rng& rng) {
  std::vector<std::uint8_t> state(n);
  const double p_attentive = p.mean_attentive_s / (p.mean_attentive_s + p.mean_distracted_s);
  std::uint8_t current = rng.uniform() < p_attentive ? 1 : 0;
  // Time (s) at which the current dwell ends; exponential dwells make the chain Markov.
  double switch_at = rng.exponential(current ? p.mean_attentive_s : p.mean_distracted_s);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = dt_s * static_cast<double>(i);
    while (t >= switch_at) {
      current = static_cast<std::uint8_t>(1 - current);
      switch_at += rng.exponential(current ? p.mean_attentive_s : p.mean_distracted_s);
    }
    state[i] = current;
  }
  return state;
}

std::vector<double> ornstein_uhlenbeck(std::size_t n, double dt_s, double sd, double tau_s,
                                       Rng& rng) {
  std::vector<double> x(n);
  const double a = std::exp(-dt_s / tau_s);
  const double innovation = sd * std::sqrt(1.0 - a * a);
  double value = sd * rng.normal();
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = value;
    value = a * value + innovation * rng.normal();
  }
  return x;
}

std::vector<double> smooth_twice(std::vector<double> x, double dt_s, double tau_s) {
  const double a = std::exp(-dt_s / tau_s);
  for (int pass = 0; pass < 2; ++pass) {
    double state = x.empty() ? 0.0 : x[0];
    for (double& v : x) v = state = a * state + (1.0 - a) * v;
  }
  return x;
}

namespace {

// Gaussian SCR pulses with log-normal areas at Poisson onsets, added to x.
void add_pulses(std::vector<double>& x, double dt_s, const DistractionParameters& p, Rng& rng) {
  const std::size_t n = x.size();
  const double duration = dt_s * static_cast<double>(n);
  const double reach = 4.0 * p.spike_width_s;  // a pulse is negligible beyond 4 s.d.
  const double norm = 1.0 / (p.spike_width_s * std::sqrt(2.0 * std::numbers::pi));
  for (double onset = rng.exponential(1.0 / p.spike_rate_per_s); onset < duration;
       onset += rng.exponential(1.0 / p.spike_rate_per_s)) {
    const double area = rng.lognormal(p.spike_area_median_uS, p.spike_area_log_sd);
    const auto first = static_cast<std::size_t>(std::max(0.0, std::ceil((onset - reach) / dt_s)));
    const auto last = std::min(n, static_cast<std::size_t>(std::floor((onset + reach) / dt_s)) + 1);
    for (std::size_t i = first; i < last; ++i) {
      const double u = (dt_s * static_cast<double>(i) - onset) / p.spike_width_s;
      x[i] += area * norm * std::exp(-0.5 * u * u);
    }
  }
}

}  // namespace

std::vector<double> distraction_source(const std::vector<std::uint8_t>& attentive, double dt_s,
                                       const DistractionParameters& p, Rng& rng) {
  const std::size_t n = attentive.size();
  const std::vector<double> noise = ornstein_uhlenbeck(n, dt_s, p.noise_sd_uS_per_s, 0.5, rng);
  std::vector<double> x(n, 0.0);
  double level = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (attentive[i]) continue;
    if (i == 0 || attentive[i - 1]) level = rng.lognormal(p.level_median_uS_per_s, p.level_log_sd);
    x[i] = level + noise[i];
  }
  if (p.spike_rate_per_s > 0.0) add_pulses(x, dt_s, p, rng);
  for (std::size_t i = 0; i < n; ++i) x[i] = attentive[i] ? 0.0 : std::max(0.0, x[i]);
  return x;
}

}  // namespace saferoute::sim
