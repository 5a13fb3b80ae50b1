// Ledalab's own fit criterion for CDA (Benedek & Kaernbach 2010; Ledalab 3.4.9's
// sdeco / sdeconv_analysis / sdeco_interimpulsefit), evaluated the way Ledalab evaluates
// it, so that a tau fitted here can be compared with Ledalab's on Ledalab's terms:
//  1. a copy of the signal decimated by the least divisor f of round(rate) that leaves
//     fewer than 3000 samples at no less than 4 Hz (every f-th sample);
//  2. on that copy: the signal extended at its start by a ramp up to its first value,
//     deconvolved by the sampled Bateman kernel (normalised to sum 1, its tail cut where it
//     falls below 1e-5), smoothed by a Gaussian of s.d. 0.2 s (a 1.6 s window); impulses
//     where a driver peak rises more than max(0.1, 0.01 / max(kernel)) above a neighbouring
//     trough; the tonic driver at knots every 10 s from the inter-impulse driver (20 s
//     windows), at most the signal there, pchip between them, lowered pairwise until the
//     tonic stays below the signal;
//  3. at the full rate with that tonic driver: phasic driver = Gaussian-smoothed
//     (deconvolved signal - tonic driver); the criterion is its discreteness (the sum of the
//     squared lengths in s of the runs where |driver| > max(0.01, max / 20), per s) plus 5
//     times its negativity (the RMS of its negative part).
// Both convolutions with the cut kernel run as exact recursions (the kernel is a
// difference of two geometric sequences), in O(n) rather than O(n x kernel length).
#pragma once

#include <vector>

namespace saferoute::eda {

struct LedalabCriterion {
  double discreteness = 0.0;
  double negativity = 0.0;
  double compound() const { return discreteness + 5.0 * negativity; }
  double tau1_s = 0.0, tau2_s = 0.0;  // after Ledalab's limits (0.001 to 10 and 20 s, 0.01 s apart)
  double analysis_rate_hz = 0.0;      // of the decimated copy
  // The same criterion on the decimated copy with its own tonic: what Ledalab's optimiser
  // minimises (step 3 is then left out: discreteness and negativity stay 0).
  double decimated_compound = 0.0;
  // Whether the full-rate deconvolution stayed bounded; if not (at high rates: 1000 Hz),
  // discreteness and negativity are the decimated copy's.
  bool full_rate = true;
};

// Ledalab's criterion for one recording at any tau: the decimated copy and the ramps,
// which do not depend on tau, are made once. Error(data) for a recording too short for
// the ramp (about 12 s) or for the tonic knots (30 s). With full_rate false, only
// decimated_compound (about 30 times cheaper at 100 Hz).
class LedalabEvaluator {
 public:
  LedalabEvaluator(const std::vector<double>& sc, double rate_hz);
  LedalabCriterion operator()(double tau1_s, double tau2_s, bool full_rate = true) const;

 private:
  std::vector<double> d_, t_, t_full_;
  std::vector<double> low_, full_;  // Ledalab's ramp, then the decimated copy or the recording
  std::size_t low_ramp_ = 0, full_ramp_ = 0;  // the ramps' lengths
  double rate_ = 0.0, low_rate_ = 0.0;
};

// LedalabEvaluator(sc, rate_hz)(tau1_s, tau2_s, full_rate).
LedalabCriterion ledalab_criterion(const std::vector<double>& sc, double rate_hz, double tau1_s,
                                   double tau2_s, bool full_rate = true);

// Ledalab's trough-to-peak SCRs: on the signal smoothed over 0.5 s (ledalab_smooth), each
// peak with the trough before it; onset the trough, amplitude the rise (uS).
struct TroughToPeak {
  double onset_s, peak_s, amplitude_uS;
};
std::vector<TroughToPeak> ledalab_trough_to_peak(const std::vector<double>& sc, double rate_hz);

// Ledalab's smoothing: a Gaussian of s.d. width / 8 samples over a window of `width` (made
// even) + 1 samples, the ends held at the first and last values; width < 1: unchanged.
std::vector<double> ledalab_smooth(const std::vector<double>& x, int width);

}  // namespace saferoute::eda
