// The simple baseline split that NeuroKit2 uses by default: a zero-phase high-pass filter
// (second-order Butterworth, forward and backward) gives the phasic part, the rest is
// tonic; the driver is the phasic part deconvolved like CDA's. One deviation from
// NeuroKit2: the phasic part is the positive part of the high-passed signal, so that the
// tonic never rises above the conductance.
#pragma once

#include <vector>

#include "eda/cda.hpp"
#include "eda/scr.hpp"

namespace saferoute::eda {

struct HighpassOptions {
  double cutoff_hz = 0.05;
  double tau1_s = 1.0, tau2_s = 3.75;  // for the driver
  double smoothing_sd_s = 0.2;
  ScrRule scr;  // which impulses are listed as SCRs
};

// Zero-phase second-order Butterworth high-pass (the ends padded by reflection about the
// end values over three time constants, so that a step in level does not ring).
std::vector<double> highpass_filter(const std::vector<double>& x, double rate_hz, double cutoff_hz);

Decomposition highpass(const std::vector<double>& sc_uS, double rate_hz,
                       const HighpassOptions& options);
// The shortest recording the high-pass decomposes (s): one period of its cutoff.
inline double highpass_minimum_s(const HighpassOptions& o) {
  return 1.0 / o.cutoff_hz;
}

}  // namespace saferoute::eda
