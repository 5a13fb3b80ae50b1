// cvxEDA (Greco et al. 2016, IEEE TBME 63(4):797-804), re-implemented from the paper: the
// z-scored conductance y = M q + B l + C d + e, where the phasic part r = M q is the
// sparse, non-negative driver p = A q passed through the Bateman response (A and M are the
// bilinear-transform ARMA model of that response), B l a cubic B-spline tonic with knots every
// 10 s and C d a constant and linear drift. The QP
//   minimise 0.5 ||M q + B l + C d - y||^2 + alpha 1'A q + 0.5 gamma ||l||^2  s.t.  A q >= 0
// is solved by a primal-dual interior-point method (Mehrotra predictor-corrector) that uses
// its structure: the q block of the Newton system is pentadiagonal (banded LDL'), the spline
// and drift block is eliminated through its small Schur complement. Time and memory are
// linear in the recording length (the Schur complement grows with the number of knots).
#pragma once

#include <vector>

#include "eda/cda.hpp"
#include "eda/scr.hpp"

namespace saferoute::eda {

struct CvxOptions {
  double tau1_s = 0.7;  // rise (the fast time constant of the response), as CdaOptions
  double tau2_s = 2.0;  // decay (the slow one)
  double knot_spacing_s = 10.0;
  double alpha = 8e-4;      // sparsity weight of the driver
  double gamma = 1e-2;      // ridge weight of the spline coefficients
  double tolerance = 1e-9;  // relative duality gap and residuals at which the solver stops
  int max_iterations = 100;
  // The QP runs at min(this, the input rate), the signal anti-aliased down to it, and its
  // driver and tonic are interpolated back: the response and the 10 s spline need no more,
  // and the interior-point method's conditioning degrades with the rate (at 400 Hz it no
  // longer converged in 100 iterations).
  double max_rate_hz = 100.0;
  ScrRule scr;  // which impulses are listed as SCRs
};

// The QP's solution on a signal y in whatever units it is given (cvxEDA expects z-scores).
struct CvxSolution {
  std::vector<double> phasic;  // r = M q
  std::vector<double> driver;  // p = A q >= 0, per s, for the response of area tau2 - tau1
  std::vector<double> tonic;   // B l + C d
  std::vector<double> spline;  // l
  std::vector<double> drift;   // d: constant, slope per recording length
  double objective = 0.0;      // the QP's value including 0.5 y'y
  double gap = 0.0;            // the duality gap at the end
  int iterations = 0;
  bool converged = false;
  bool rounding_stopped = false;  // the Newton matrix lost definiteness before convergence
};

CvxSolution cvx_solve(const std::vector<double>& y, double rate_hz, const CvxOptions& options);

// The decomposition of skin conductance in uS: z-scored, solved, and brought back to uS.
// As for every method, phasic = SC - tonic: cvxEDA's phasic part M q plus its residual.
// The driver is rescaled to the unit-area response (times tau2 - tau1) so that it means
// what CDA's driver means: uS/s of conductance change per unit area of the response.
Decomposition cvx(const std::vector<double>& sc_uS, double rate_hz, const CvxOptions& options);
// The shortest recording cvx decomposes (s): two knot spacings.
inline double cvx_minimum_s(const CvxOptions& o) {
  return 2.0 * o.knot_spacing_s;
}

}  // namespace saferoute::eda
