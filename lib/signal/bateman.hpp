// Convolution with the unit-area Bateman impulse response of skin conductance,
//   h(t) = (e^(-t/tau_slow) - e^(-t/tau_fast)) / (tau_slow - tau_fast),
// by the exact recursion of its two exponentials, the input held over the step that ends
// at each sample. The simulator makes skin conductance with it, eda-preprocess undoes it.
#pragma once

#include <span>
#include <vector>

namespace saferoute::signal {

enum class BatemanStart {
  at_rest,    // nothing before the first sample: the output starts from 0
  in_steady,  // as if x[0] had always been there: the output starts at x[0]
};

std::vector<double> bateman_convolve(std::span<const double> x, double dt_s, double tau_fast_s,
                                     double tau_slow_s, BatemanStart start);

}  // namespace saferoute::signal
