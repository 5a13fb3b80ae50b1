// Linear filters and interpolation for EDA analysis on uniformly sampled signals.
#pragma once

#include <span>
#include <vector>

namespace saferoute::eda {

// The signal convolved with a Gaussian of standard deviation sd_s, or with its first or
// second derivative (order 0, 1, 2): smoothing, and smoothed derivatives (per s, per s^2).
// The ends are extended by their first and last value (a signal at rest before and after).
std::vector<double> gaussian_filter(std::span<const double> x, double rate_hz, double sd_s,
                                    int order = 0);

// out[j] = sum_k window[k] x[clamp(j + h - k)] for a window of 2h + 1 taps (a convolution,
// the ends held at the first and last values): directly for windows up to 257 taps (the
// plain sums), by FFT for longer ones (a 0.2 s Gaussian at 1000 Hz is 2001 taps; rounding
// of order 1e-15 of the signal).
std::vector<double> convolve_clamped(std::span<const double> x, std::span<const double> window);

// A signal at rate `from_hz` brought to rate `to_hz` (any ratio): Gaussian anti-alias
// filtering when going down (-40 dB at the new Nyquist frequency), then linear
// interpolation at k / to_hz, k = 0 .. while inside the signal.
std::vector<double> resample(std::span<const double> x, double from_hz, double to_hz);

// Shape-preserving piecewise cubic Hermite interpolation (Fritsch-Carlson, as pchip): no
// overshoot between knots. Knots strictly increasing. The end slopes: the end intervals'
// own (secant), or the three-point formula of MATLAB's and Octave's pchip (SLATEC PCHIM,
// kept shape-preserving). Queries outside are held constant, or with `extrapolate` follow
// the end pieces' cubics (as ppval does).
enum class PchipEnds { secant, three_point };
std::vector<double> pchip(std::span<const double> knots_t, std::span<const double> knots_v,
                          std::span<const double> queries, PchipEnds ends = PchipEnds::secant,
                          bool extrapolate = false);

}  // namespace saferoute::eda
