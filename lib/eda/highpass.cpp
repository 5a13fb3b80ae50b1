#include "eda/highpass.hpp"

#include <algorithm>
#include <cmath>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace saferoute::eda {
namespace {

// One pass of the bilinear-transform Butterworth high-pass (direct form II transposed).
std::vector<double> filter_once(const std::vector<double>& x, double rate, double cutoff) {
  const double k = std::tan(M_PI * cutoff / rate), q = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + q * k + k * k);
  const double b0 = norm, b1 = -2.0 * norm, b2 = norm;
  const double a1 = 2.0 * (k * k - 1.0) * norm, a2 = (1.0 - q * k + k * k) * norm;
  std::vector<double> y(x.size());
  // Start at rest under the input x[0], where a high-pass gives 0: with y = 0 the states
  // satisfy z2 = b2 x0 and z1 = b1 x0 + z2, and then out = b0 x0 + z1 = (b0 + b1 + b2) x0 = 0.
  double z2 = b2 * x[0];
  double z1 = b1 * x[0] + z2;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double out = b0 * x[i] + z1;
    z1 = b1 * x[i] - a1 * out + z2;
    z2 = b2 * x[i] - a2 * out;
    y[i] = out;
  }
  return y;
}

}  // namespace

std::vector<double> highpass_filter(const std::vector<double>& x, double rate, double cutoff) {
  if (x.empty()) return {};
  if (!(cutoff > 0.0 && cutoff < rate / 2.0))
    io::fail_usage("the high-pass cutoff must be in (0, rate / 2)");
  // Reflect about the end values (odd extension) over three time constants of the filter.
  const auto pad =
      std::min(x.size() - 1, static_cast<std::size_t>(3.0 * rate / (2.0 * M_PI * cutoff)));
  std::vector<double> ext;
  ext.reserve(x.size() + 2 * pad);
  for (std::size_t i = pad; i > 0; --i) ext.push_back(2.0 * x.front() - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) ext.push_back(2.0 * x.back() - x[x.size() - 1 - i]);
  std::vector<double> forward = filter_once(ext, rate, cutoff);
  std::vector<double> reversed(forward.rbegin(), forward.rend());
  const std::vector<double> backward = filter_once(reversed, rate, cutoff);
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = backward[backward.size() - 1 - (pad + i)];
  return y;
}

Decomposition highpass(const std::vector<double>& sc, double rate, const HighpassOptions& o) {
  io::check_range(io::range::eda_rate, rate, "sampling rate");
  for (double v : sc) {
    if (!std::isfinite(v)) io::fail_data("skin conductance has a non-finite value");
  }
  if (static_cast<double>(sc.size()) / rate < highpass_minimum_s(o)) {
    io::fail_data("the recording is too short for a " + io::format_general(o.cutoff_hz, 3) +
                  " Hz high-pass: at least one period (" +
                  io::format_general(1.0 / o.cutoff_hz, 4) + " s) is needed");
  }
  Decomposition d;
  d.tau1_s = o.tau1_s;
  d.tau2_s = o.tau2_s;
  // The phasic part is the positive part of the high-passed signal: between responses a
  // high-pass swings below zero, and SC minus it would put the tonic above the conductance.
  // The driver is the positive part of the whole high-passed signal's, so that a response
  // rising out of such a swing still has its impulse, and no window of it integrates to
  // less than zero (half of the deconvolved high-pass's mass is its undershoot).
  const std::vector<double> high = highpass_filter(sc, rate, o.cutoff_hz);
  d.driver = deconvolve(high, rate, o.tau1_s, o.tau2_s, o.smoothing_sd_s);
  for (double& v : d.driver) v = std::max(0.0, v);
  d.phasic_uS.resize(sc.size());
  d.tonic_uS.resize(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) {
    d.phasic_uS[i] = std::max(0.0, high[i]);
    d.tonic_uS[i] = sc[i] - d.phasic_uS[i];
  }
  d.tonic_driver = deconvolve(d.tonic_uS, rate, o.tau1_s, o.tau2_s, o.smoothing_sd_s);
  d.scrs = find_scrs(d.driver, rate, o.tau1_s, o.tau2_s, o.scr);
  return d;
}

}  // namespace saferoute::eda
