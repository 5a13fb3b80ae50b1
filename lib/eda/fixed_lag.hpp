// CDA with a fixed lag, for skin conductance that arrives live: the driver at time t is
// final once the recording reaches t + lag. Each step, CDA (at fixed time constants)
// decomposes the window of the last `window_s` seconds, and the samples that have just
// fallen `lag_s` behind its end are taken from it; the offline decomposition looks at the
// whole recording, this one at most `lag_s` ahead. Its error against the offline CDA
// shrinks with the lag (the tonic estimate, the smoothing and the deconvolution all look
// ahead): measured in docs/methods/eda.md.
#pragma once

#include <vector>

#include "eda/cda.hpp"

namespace saferoute::eda {

struct FixedLagOptions {
  double lag_s = 10.0;     // how far the decomposition may look ahead
  double window_s = 90.0;  // how far back each step's decomposition looks (at least CDA's
                           // shortest recording, cda_minimum_s)
  double step_s = 1.0;     // how often the window moves (the output's latency granularity)
};

// The phasic driver (uS/s) of the whole recording, each sample computed from the samples up
// to lag_s after it (the last lag_s of the recording from the recording's end); CDA's
// options as given, with its time constants fixed (a fit needs the whole recording).
std::vector<double> fixed_lag_driver(const std::vector<double>& sc_uS, double rate_hz,
                                     CdaOptions options, const FixedLagOptions& lag);

}  // namespace saferoute::eda
