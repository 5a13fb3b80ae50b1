#include "eda/plausibility.hpp"

#include <algorithm>

#include "io/csv.hpp"
#include "io/log.hpp"

namespace saferoute::eda {

double scrs_per_minute(const Recording& r, const Decomposition& d, double least_uS) {
  const double minutes = (r.t_s.back() - r.t_s.front()) / 60.0;
  const auto counted = std::count_if(d.scrs.begin(), d.scrs.end(),
                                     [&](const Scr& s) { return s.amplitude_uS >= least_uS; });
  return minutes > 0.0 ? static_cast<double>(counted) / minutes : 0.0;
}

std::vector<std::string> plausibility_warnings(const Recording& r, const Decomposition& d,
                                               bool fitted_tau, const Plausibility& p) {
  std::vector<std::string> out;
  const auto [tau_low, tau_high] = std::minmax(d.tau1_s, d.tau2_s);
  if (tau_high < p.least_tau_ratio * tau_low) {
    out.push_back("tau1 " + io::format_general(d.tau1_s, 3) + " s and tau2 " +
                  io::format_general(d.tau2_s, 3) + " s are within " +
                  io::format_general(100.0 * (p.least_tau_ratio - 1.0), 3) +
                  "% of each other: the response's rise and decay are not told apart (" +
                  (fitted_tau ? "fix tau with " + io::option("fixed-tau")
                              : "look at " + io::option("tau1") + " and " + io::option("tau2")) +
                  ")");
  }
  if (!d.tonic_uS.empty()) {
    const auto lowest = std::min_element(d.tonic_uS.begin(), d.tonic_uS.end());
    if (*lowest < p.least_tonic_uS) {
      const auto at = static_cast<std::size_t>(lowest - d.tonic_uS.begin());
      out.push_back("the tonic goes down to " + io::format_general(*lowest, 3) +
                    " uS at t = " + io::format_general(r.t_s[at], 6) +
                    " s: a conductance below 0 absorbed artefacts or a drift (look at " +
                    io::option("plot") + ")");
    }
  }
  const double rate = scrs_per_minute(r, d, p.counted_amplitude_uS);
  if (rate < p.least_scrs_per_minute || rate > p.most_scrs_per_minute) {
    out.push_back(
        io::format_general(rate, 3) + " SCRs of " + io::format_general(p.counted_amplitude_uS, 3) +
        " uS or more per minute, outside the " + io::format_general(p.least_scrs_per_minute, 3) +
        " to " + io::format_general(p.most_scrs_per_minute, 3) + " of skin conductance (" +
        (rate > p.most_scrs_per_minute ? "motion artefacts taken for responses? "
                                       : "a flat or clipped signal? ") +
        "look at " + io::option("plot") + " and " + io::option("scr-min") + ")");
  }
  return out;
}

}  // namespace saferoute::eda
