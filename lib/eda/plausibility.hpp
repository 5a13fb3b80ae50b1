// What a decomposition of a real recording should look like, checked on every run: the
// signs that artefacts, a wrong unit or a degenerate fit have gone into it.
#pragma once

#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "eda/recording.hpp"

namespace saferoute::eda {

// The ranges the checks hold a decomposition to.
struct Plausibility {
  double least_tau_ratio = 1.2;  // tau2 / tau1 below it: the two time constants coincide
  // SCRs of at least `counted_amplitude_uS` per minute: at rest and in tasks recordings
  // have about 1 to 20 (Boucsein, Electrodermal Activity, 2012); above 30 they are mostly
  // motion artefacts. Smaller SCRs are not counted: a clean event-related recording
  // (NeuroKit2's, 100 Hz) has 40 a minute above 0.01 uS and 19.6 above 0.05 uS.
  double counted_amplitude_uS = 0.05;
  double least_scrs_per_minute = 0.5, most_scrs_per_minute = 30.0;
  double least_tonic_uS = 0.0;  // the tonic is a conductance: below 0 it absorbed artefacts
};

// SCRs of at least `least_uS` per minute of the recording's whole span.
double scrs_per_minute(const Recording& r, const Decomposition& d, double least_uS = 0.0);

// One message per check that fails, each naming the option or output to look at (empty:
// every check holds). `fitted_tau`: tau came from the fit (cda), not from the options.
std::vector<std::string> plausibility_warnings(const Recording& r, const Decomposition& d,
                                               bool fitted_tau, const Plausibility& p = {});

}  // namespace saferoute::eda
