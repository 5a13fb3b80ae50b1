// Skin conductance responses, one definition for every method: an SCR is an impulse of
// the phasic driver (a peak above quiet_uS_s and the samples around it down to the troughs
// on either side, or to where the driver falls to quiet_uS_s), impulses separated only by
// a quiet stretch (|driver| <= quiet_uS_s) shorter than merge_gap_s being one (a burst of
// cvx's spikes, between which its driver is zero to solver precision), with an amplitude
// of at least min_amplitude_uS: the maximum of the impulse reconvolved with the unit-area
// Bateman response, as Ledalab measures it. A smooth driver (cda's) dips below zero or
// stays above the quiet level between responses, so its impulses are not merged.
#pragma once

#include <cstddef>
#include <vector>

namespace saferoute::eda {

struct Scr {
  double onset_s, peak_s;  // the impulse's start and its driver peak, from the recording's start
  double amplitude_uS;     // the peak of its reconvolved response
};

struct ScrRule {
  double min_amplitude_uS = 0.01;  // the field's usual threshold
  double merge_gap_s = 0.5;
  double quiet_uS_s = 1e-3;
};

// The samples around a local maximum at `peak` down to where d stops falling away from it,
// or stops being above `floor` (-infinity: down to the troughs): [left, right], inclusive.
// One definition of an impulse's extent for the SCR list and for CDA's impulse mask.
struct Extent {
  std::size_t left, right;
};
Extent falling_away(const std::vector<double>& d, std::size_t peak, double floor);

std::vector<Scr> find_scrs(const std::vector<double>& driver, double rate_hz, double tau1_s,
                           double tau2_s, const ScrRule& rule);

}  // namespace saferoute::eda
