// Deterministic random numbers. std::mt19937_64 is specified exactly by the standard, but
// std::normal_distribution and friends are not (libstdc++ and libc++ differ), so the
// distributions are written here: the same seed gives the same study on every platform.
#pragma once

#include <cstdint>
#include <random>

namespace saferoute {

// SplitMix64 finaliser: derives independent seeds from (seed, stream) pairs, so that each
// participant's draws depend only on the study seed and its own index.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  double uniform();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();                       // N(0, 1), Box-Muller
  double normal(double mean, double sd) { return mean + sd * normal(); }
  double exponential(double mean);  // mean > 0
  double lognormal(double median, double log_sd);
  // Fisher-Yates shuffle of [first, last).
  template <typename It>
  void shuffle(It first, It last) {
    for (auto n = last - first; n > 1; --n) {
      const auto j = static_cast<decltype(n)>(uniform() * static_cast<double>(n));
      std::swap(first[n - 1], first[j]);
    }
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace saferoute
