// How close two decompositions are: the measures the tests and the benchmark report.
#pragma once

#include <vector>

namespace saferoute::eda {

// Pearson's correlation of the first min(a, b) samples.
double correlation(const std::vector<double>& a, const std::vector<double>& b);

// RMS of a - b over the first min(a, b) samples.
double rms_difference(const std::vector<double>& a, const std::vector<double>& b);

// Means over consecutive 0.1 s cells: a signal "at 10 Hz" as feature-extract samples it
// (a cell's mean keeps the area of short bursts that point sampling would alias).
std::vector<double> at_10hz(const std::vector<double>& x, double rate_hz);

}  // namespace saferoute::eda
