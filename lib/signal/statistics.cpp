#include "signal/statistics.hpp"

#include <cmath>

namespace saferoute::signal {

MeanSd mean_and_sd(std::span<const double> x) {
  const auto n = static_cast<double>(x.size());
  double sum = 0.0;
  for (double v : x) sum += v;
  MeanSd out;
  out.mean = sum / n;
  double squares = 0.0;
  for (double v : x) squares += (v - out.mean) * (v - out.mean);
  out.sd = std::sqrt(squares / n);
  return out;
}

}  // namespace saferoute::signal
