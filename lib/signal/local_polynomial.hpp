// A smoothing differentiator: at each query time, a least-squares polynomial is fitted to
// the samples within +-half_window of it, and its value and slope there are returned.
// On uniform samples this is the Savitzky-Golay filter; unlike SG it also takes tracker
// data with jittered or missing time stamps, and evaluates at any time (so it resamples
// and differentiates in one step). Raw finite differences of noisy tracker positions are
// far too noisy for velocities.
#pragma once

#include <span>
#include <vector>

namespace saferoute::signal {

struct LocalPolynomialOptions {
  double half_window_s = 0.25;  // samples within +-this of the query are fitted
  int degree = 2;               // 1 (local line) .. 4
};

struct ValueAndRate {
  std::vector<double> value;  // smoothed signal at the queries
  std::vector<double> rate;   // its time derivative (units per second)
};

// t strictly increasing, with at least degree + 2 samples (so the fit is overdetermined
// and smooths): throws std::invalid_argument otherwise. Where fewer than degree + 2
// samples lie within +-half_window of a query (in a gap of the data), the window widens
// to the nearest degree + 2 samples. Near the ends of the data the window is one-sided,
// and the fit's slope is noisier (about 8x the variance of a centred window).
ValueAndRate local_polynomial_fit(std::span<const double> t, std::span<const double> x,
                                  std::span<const double> queries,
                                  const LocalPolynomialOptions& options = {});

}  // namespace saferoute::signal
