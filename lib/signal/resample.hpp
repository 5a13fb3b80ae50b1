// Resampling of sampled signals onto uniform time grids.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace saferoute::signal {

// The grid points k / rate_hz (k integer) inside [t_begin, t_end]. Points are multiples of
// the period, so grids built from different spans of the same rate line up exactly.
std::vector<double> uniform_grid(double t_begin, double t_end, double rate_hz);

// The median of the steps t[i] - t[i-1]: a sampled signal's period, untouched by the pauses
// and gaps a mean would take in. t needs at least 2 samples; throws std::invalid_argument
// otherwise.
double median_step(std::span<const double> t);

// Linear interpolation of (t, v) at each query time. t must be strictly increasing with at
// least one sample and every query inside [t.front(), t.back()]; throws
// std::invalid_argument otherwise. Queries need not be sorted.
std::vector<double> interpolate_linear(std::span<const double> t, std::span<const double> v,
                                       std::span<const double> queries);

// The mean of the piecewise-linear interpolant of (t, v) over [q - w/2, q + w/2] for each
// query q, with w = window_s; the window is clipped to [t.front(), t.back()]. Unlike point
// interpolation it keeps the area of short pulses when going to a lower rate (an exact box
// anti-alias filter), and equals linear interpolation as w -> 0.
std::vector<double> interval_mean(std::span<const double> t, std::span<const double> v,
                                  std::span<const double> queries, double window_s);

}  // namespace saferoute::signal
