#include "signal/bateman.hpp"

#include <cmath>

namespace saferoute::signal {

std::vector<double> bateman_convolve(std::span<const double> x, double dt_s, double tau_fast_s,
                                     double tau_slow_s, BatemanStart start) {
  // Each exponential e^(-t/tau) convolved with a step-held input obeys
  //   y[i] = e^(-dt/tau) y[i-1] + tau (1 - e^(-dt/tau)) u[i].
  const double a_fast = std::exp(-dt_s / tau_fast_s), a_slow = std::exp(-dt_s / tau_slow_s);
  const double g_fast = tau_fast_s * (1.0 - a_fast), g_slow = tau_slow_s * (1.0 - a_slow);
  std::vector<double> y(x.size());
  if (x.empty()) return y;
  // In steady state under a constant input u each branch holds tau * u.
  const bool steady = start == BatemanStart::in_steady;
  double fast = steady ? tau_fast_s * x[0] : 0.0, slow = steady ? tau_slow_s * x[0] : 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    fast = a_fast * fast + g_fast * x[i];
    slow = a_slow * slow + g_slow * x[i];
    y[i] = (slow - fast) / (tau_slow_s - tau_fast_s);
  }
  return y;
}

}  // namespace saferoute::signal
