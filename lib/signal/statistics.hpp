// The mean and the (population) standard deviation of a series, summed in order, for the
// readers and methods that z-score or normalise a signal.
#pragma once

#include <span>

namespace saferoute::signal {

struct MeanSd {
  double mean = 0.0;
  double sd = 0.0;  // sqrt(sum (x - mean)^2 / n); 0 for a constant series
};
// Of a non-empty series (the sums run from the first value to the last).
MeanSd mean_and_sd(std::span<const double> x);

}  // namespace saferoute::signal
