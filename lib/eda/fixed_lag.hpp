// CDA with a fixed lag, for skin conductance that arrives live: the driver at time t is
// final once the recording reaches t + lag. Each step, CDA (at fixed time constants)
// decomposes the window of the last `window_s` seconds, and the samples that have just
// fallen `lag_s` behind its end are taken from it; the offline decomposition looks at the
// whole recording, this one at most `lag_s` ahead. Its error against the offline CDA
// shrinks with the lag (the tonic estimate, the smoothing and the deconvolution all look
// ahead): measured in docs/methods/eda.md.
#pragma once

#include <cstddef>
#include <vector>

#include "eda/cda.hpp"

namespace saferoute::eda {

struct FixedLagOptions {
  double lag_s = 10.0;     // how far the decomposition may look ahead
  double window_s = 90.0;  // how far back each step's decomposition looks (at least CDA's
                           // shortest recording, cda_minimum_s)
  double step_s = 1.0;     // how often the window moves (the output's latency granularity)
};

// One sample of the decomposition, once final.
struct FinalSample {
  std::size_t index = 0;  // in the recording, from 0
  double driver = 0.0;    // phasic driver (uS/s)
  double tonic_uS = 0.0, phasic_uS = 0.0;
};

// The decomposition as the samples arrive: push() each one; it returns the samples that
// it made final (none, or a step's worth, in order); finish() at the recording's end
// returns the rest. Keeps only the last window of samples.
class FixedLagDecomposer {
 public:
  FixedLagDecomposer(double rate_hz, CdaOptions options, const FixedLagOptions& lag);
  std::vector<FinalSample> push(double sc_uS);
  std::vector<FinalSample> finish();
  std::size_t received() const { return offset_ + recent_.size(); }

 private:
  // Decomposes the window that ends with the last sample; the samples before `final_end`
  // not yet final become final.
  std::vector<FinalSample> decompose(std::size_t final_end);

  double rate_hz_;
  CdaOptions options_;
  std::size_t span_, behind_, step_;  // samples
  std::size_t next_end_;              // the recording's length at the next step
  std::size_t done_ = 0;              // samples final so far
  std::size_t offset_ = 0;            // the recording's index of recent_[0]
  std::vector<double> recent_;        // the samples of the last window (and a few more)
};

// The phasic driver (uS/s) of the whole recording, each sample computed from the samples up
// to lag_s after it (the last lag_s of the recording from the recording's end); CDA's
// options as given, with its time constants fixed (a fit needs the whole recording).
std::vector<double> fixed_lag_driver(const std::vector<double>& sc_uS, double rate_hz,
                                     CdaOptions options, const FixedLagOptions& lag);

}  // namespace saferoute::eda
