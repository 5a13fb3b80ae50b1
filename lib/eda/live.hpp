// eda-track's loop: skin conductance decomposed as it arrives (eda::FixedLagDecomposer),
// each sample written once it is final.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

#include "eda/fixed_lag.hpp"

namespace saferoute::eda {

struct LiveOptions {
  double rate_hz = 0.0;  // 0: from the first two rows' t_s
  CdaOptions cda;        // its time constants are used as given (no fit)
  FixedLagOptions lag;
};

// Rows t_s (s), sc_uS (uS) from `in` (`source` names it) as they arrive; for each sample,
// once final (lag_s after it, or at the input's end), a row t_s, sc_uS, tonic_uS,
// phasic_uS, driver (uS/s) on `out`, as eda-preprocess writes them: a step's rows at once,
// flushed when the next input row has yet to arrive. The samples must be evenly spaced at
// the rate (each t_s within 1% of a period of its place on the grid): Error(data) with the
// line otherwise. Returns the number of samples.
std::size_t track_eda_stream(std::istream& in, const std::string& source, std::ostream& out,
                             const LiveOptions& options);

}  // namespace saferoute::eda
