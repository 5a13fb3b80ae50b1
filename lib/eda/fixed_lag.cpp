#include "eda/fixed_lag.hpp"

#include <algorithm>
#include <cmath>

namespace saferoute::eda {

std::vector<double> fixed_lag_driver(const std::vector<double>& sc_uS, double rate_hz,
                                     CdaOptions options, const FixedLagOptions& lag) {
  options.fit_tau = false;
  const auto samples = [&](double s) {
    return static_cast<std::size_t>(std::llround(s * rate_hz));
  };
  const std::size_t n = sc_uS.size(), window = std::max<std::size_t>(samples(lag.window_s), 2),
                    behind = samples(lag.lag_s),
                    step = std::max<std::size_t>(samples(lag.step_s), 1);
  // CDA needs a few tonic windows: before that much has arrived nothing is final.
  const std::size_t shortest = samples(cda_minimum_s(options));
  const std::size_t span = std::max(window, shortest);
  std::vector<double> driver(n, 0.0);
  std::size_t done = 0;  // samples final so far
  for (std::size_t end = std::min(n, std::max(step, shortest));; end = std::min(n, end + step)) {
    // At the recording's end every sample left is final: nothing more will arrive.
    const std::size_t final_end = end == n ? n : (end > behind ? end - behind : 0);
    if (final_end > done) {
      const std::size_t begin = end > span ? end - span : 0;
      const std::vector<double> part(sc_uS.begin() + static_cast<std::ptrdiff_t>(begin),
                                     sc_uS.begin() + static_cast<std::ptrdiff_t>(end));
      const Decomposition d = cda(part, rate_hz, options);
      for (std::size_t i = std::max(done, begin); i < final_end; ++i)
        driver[i] = d.driver[i - begin];
      done = final_end;
    }
    if (end == n) break;
  }
  return driver;
}

}  // namespace saferoute::eda
