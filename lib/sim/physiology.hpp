// Building blocks of the simulated electrodermal physiology. All series are on a uniform
// grid with step dt_s.
#pragma once

#include <cstdint>
#include <vector>

#include "random/random.hpp"
#include "sim/parameters.hpp"

namespace saferoute::sim {

// Attention as a continuous-time Markov chain sampled every dt: 1 = attentive,
// 0 = distracted. Dwell times are exponential with the given means; the first state is
// drawn from the stationary distribution.
std::vector<std::uint8_t> simulate_attention(std::size_t n, double dt_s,
                                             const AttentionParameters& p, Rng& rng);

// Ornstein-Uhlenbeck noise with stationary s.d. `sd` and time constant `tau_s` (exact
// discretisation), starting from its stationary distribution.
std::vector<double> ornstein_uhlenbeck(std::size_t n, double dt_s, double sd, double tau_s,
                                       Rng& rng);

// The distracted random source, for the samples where attentive[i] == 0: per distracted
// episode a log-normal level, plus Ornstein-Uhlenbeck noise and Gaussian SCR pulses at
// Poisson onsets, clipped at 0. Attentive samples get 0.
std::vector<double> distraction_source(const std::vector<std::uint8_t>& attentive, double dt_s,
                                       const DistractionParameters& p, Rng& rng);

// x through two cascaded first-order low-passes of time constant tau_s (exact discrete
// exponential smoothing, each starting at x[0]).
std::vector<double> smooth_twice(std::vector<double> x, double dt_s, double tau_s);

}  // namespace saferoute::sim
