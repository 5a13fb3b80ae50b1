// Continuous Decomposition Analysis (Benedek & Kaernbach 2010), re-implemented from the
// method's description: skin conductance = (tonic driver + phasic driver) convolved with the
// unit-area Bateman impulse response; the driver is recovered by deconvolution, the tonic
// driver from its inter-impulse stretches, and tau1, tau2 are fitted so that the phasic
// driver is compact (low indistinctness) and non-negative.
//
// Deconvolution here is the exact inverse operator of the unit-area Bateman response,
// driver = (1 + tau1 d/dt)(1 + tau2 d/dt) SC, applied together with the Gaussian smoothing
// (SD 0.2 s) that Ledalab applies after deconvolving: SC convolved with the Gaussian and
// its first two derivatives. This is stable at any sampling rate (a recursive division by
// the sampled kernel's first tap amplifies noise without bound as the rate grows).
#pragma once

#include <optional>
#include <vector>

#include "eda/ledalab.hpp"
#include "eda/scr.hpp"

namespace saferoute::eda {

// What the tau fit minimises: Ledalab's own criterion (eda/ledalab.hpp: on Ledalab's
// decimated copy, the optima compared at the full rate, as Ledalab reports it), or the same
// formula on this decomposition at its analysis rate (the tool's own, the one that measures
// the driver this tool writes; it also needs no decimation by a divisor of the rate).
enum class FitCriterion { ledalab, analysis };

struct CdaOptions {
  double tau1_s = 1.0;   // rise; the starting value when fitting
  double tau2_s = 3.75;  // decay
  bool fit_tau = true;
  FitCriterion criterion = FitCriterion::ledalab;
  double analysis_rate_hz = 25.0;  // the signal is analysed at min(this, its own rate)
  double smoothing_sd_s = 0.2;     // Gaussian smoothing of the driver
  double tonic_grid_s = 10.0;      // tonic driver knots every grid_s ...
  double tonic_window_s = 20.0;    // ... from the inter-impulse driver within this window
  // uS/s: a driver peak that rises less than this above both neighbouring troughs is not
  // an impulse (for the tonic estimate). Ledalab's threshold grows with the sampling rate.
  double impulse_threshold = 0.3;
  ScrRule scr;  // which impulses are listed as SCRs
  // The tau fit's starts run on this many threads (0: all cores); the result does not
  // depend on it.
  int threads = 0;
};

struct Criteria {
  double indistinctness = 0.0;  // sum of squared lengths (s^2) of the runs where the phasic
                                // driver is above 5% of its maximum, per s
  double negativity = 0.0;      // RMS of the negative part of the phasic driver (uS/s)
  double compound() const { return indistinctness + 5.0 * negativity; }
};

struct Decomposition {
  double tau1_s = 0.0, tau2_s = 0.0;
  std::vector<double> driver;               // phasic driver (uS/s), at the input rate
  std::vector<double> tonic_driver;         // uS/s
  std::vector<double> tonic_uS;             // tonic driver convolved with the response
  std::vector<double> phasic_uS;            // SC - tonic
  Criteria criteria;                        // at the analysis rate
  std::optional<LedalabCriterion> ledalab;  // cda: Ledalab's criterion at the tau reported
  std::vector<Scr> scrs;
  int evaluations = 0;        // decompositions tried while fitting tau
  double qp_objective = 0.0;  // cvx: the QP's optimum (z units)
  int solver_iterations = 0;  // cvx: interior-point iterations
};

// A signal convolved with a Gaussian and its first two derivatives (per s, per s^2).
struct SmoothedDerivatives {
  SmoothedDerivatives(const std::vector<double>& x, double rate_hz, double sd_s);
  // (1 + tau1 d/dt)(1 + tau2 d/dt) of the smoothed signal.
  std::vector<double> driver(double tau1_s, double tau2_s) const;
  std::vector<double> value, first, second;
};

// The smoothed driver of a signal: (1 + tau1 d/dt)(1 + tau2 d/dt)(G * x), G the Gaussian of
// s.d. sd_s: the exact inverse of the unit-area Bateman response, smoothed.
std::vector<double> deconvolve(const std::vector<double>& x, double rate_hz, double tau1_s,
                               double tau2_s, double sd_s);

// sc_uS sampled at rate_hz (any positive rate, also non-integer). Error(data) for fewer
// than 3 tonic windows' worth of samples or non-finite values.
Decomposition cda(const std::vector<double>& sc_uS, double rate_hz, const CdaOptions& options);
// The shortest recording cda decomposes (s): three tonic windows.
inline double cda_minimum_s(const CdaOptions& o) {
  return 3.0 * o.tonic_window_s;
}

}  // namespace saferoute::eda
