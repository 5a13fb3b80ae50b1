// Artefacts of real skin-conductance recordings (electrodes lifting off, motion, clipping),
// found by the published rules of Kleckner et al. 2018 ("Simple, transparent, and flexible
// automated quality assessment procedures for ambulatory electrodermal activity data", IEEE
// TBME 65(7)), and repaired by linear interpolation across them, as PsPM's pspm_scr_pp
// removes such samples before a model sees them.
#pragma once

#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "eda/recording.hpp"

namespace saferoute::eda {

enum class ArtefactHandling {
  repair,  // flag and interpolate across before the decomposition (the default)
  flag,    // flag only: the decomposition sees the samples as they are
  off,     // no detection
};

struct ArtefactRules {
  // Rule 1: skin conductance outside this range (uS) is invalid.
  double lowest_uS = 0.05, highest_uS = 60.0;
  // Rule 2: a change faster than this (uS/s), measured over `slope_span_s` (at least one
  // sample step), is invalid: skin conductance does not rise or fall by 10 uS in a second.
  double fastest_uS_s = 10.0, slope_span_s = 0.25;
  // Rule 4: samples this close (s) to an invalid one are invalid too (the transition).
  double margin_s = 5.0;
};

struct Artefact {
  double start_s, end_s;  // t_s of the first and last sample flagged
  std::string reason;     // "below 0.05 uS", "above 60 uS", "faster than 10 uS/s"
};

// The intervals the rules flag, in order, within each segment of the recording (merged where
// their margins meet).
std::vector<Artefact> find_artefacts(const Recording& r, const ArtefactRules& rules = {});

// Their total span (s).
double flagged_seconds(const std::vector<Artefact>& artefacts);

// The samples of every artefact replaced by the straight line between the valid samples on
// either side (the nearest valid value at a segment's ends). Error(data) when no valid
// sample is left in a segment.
void repair_artefacts(Recording& r, const std::vector<Artefact>& artefacts);

// The SCRs whose onset or peak falls in an artefact, removed from d.scrs; their number.
std::size_t drop_scrs_in_artefacts(Decomposition& d, const Recording& r,
                                   const std::vector<Artefact>& artefacts);

}  // namespace saferoute::eda
