#include "eda/scr.hpp"

#include <algorithm>
#include <cmath>

#include "signal/bateman.hpp"

namespace saferoute::eda {
namespace {

struct Impulse {
  std::size_t left, peak, right;  // samples, inclusive
};

// Every local maximum above the quiet level, extended while the driver falls away from it
// and stays above that level.
std::vector<Impulse> impulses(const std::vector<double>& d, double quiet) {
  std::vector<Impulse> out;
  std::size_t i = 1;
  while (i + 1 < d.size()) {
    if (!(d[i] > d[i - 1] && d[i] >= d[i + 1]) || !(d[i] > quiet)) {
      ++i;
      continue;
    }
    const auto [left, right] = falling_away(d, i, quiet);
    out.push_back({left, i, right});
    i = right + 1;
  }
  return out;
}

// The peak of the response to the driver's positive part over [left, right].
double reconvolved_peak(const std::vector<double>& d, std::size_t left, std::size_t right,
                        double rate, double tau1, double tau2) {
  const auto tail = static_cast<std::size_t>(std::ceil(5.0 * std::max(tau1, tau2) * rate)) + 2;
  std::vector<double> x(right - left + 1 + tail, 0.0);
  for (std::size_t k = left; k <= right; ++k) x[k - left] = std::max(0.0, d[k]);
  const std::vector<double> y = signal::bateman_convolve(
      x, 1.0 / rate, std::min(tau1, tau2), std::max(tau1, tau2), signal::BatemanStart::at_rest);
  return *std::max_element(y.begin(), y.end());
}

}  // namespace

Extent falling_away(const std::vector<double>& d, std::size_t peak, double floor) {
  std::size_t left = peak, right = peak;
  while (left > 0 && d[left - 1] <= d[left] && d[left - 1] > floor) --left;
  while (right + 1 < d.size() && d[right + 1] <= d[right] && d[right + 1] > floor) ++right;
  return {left, right};
}

std::vector<Scr> find_scrs(const std::vector<double>& driver, double rate, double tau1, double tau2,
                           const ScrRule& rule) {
  std::vector<Impulse> merged;
  const auto quiet_between = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from + 1; k < to; ++k)
      if (std::abs(driver[k]) > rule.quiet_uS_s) return false;
    return true;
  };
  for (const Impulse& p : impulses(driver, rule.quiet_uS_s)) {
    // Only a quiet stretch (not a shared trough, not a dip below zero) between them, shorter
    // than the rule's gap: one SCR.
    if (!merged.empty() && p.left > merged.back().right &&
        static_cast<double>(p.left - merged.back().right) / rate < rule.merge_gap_s &&
        quiet_between(merged.back().right, p.left)) {
      Impulse& m = merged.back();
      if (driver[p.peak] > driver[m.peak]) m.peak = p.peak;
      m.right = p.right;
      continue;
    }
    merged.push_back(p);
  }
  std::vector<Scr> out;
  for (const Impulse& m : merged) {
    const double amplitude = reconvolved_peak(driver, m.left, m.right, rate, tau1, tau2);
    if (amplitude < rule.min_amplitude_uS) continue;
    out.push_back(
        {static_cast<double>(m.left) / rate, static_cast<double>(m.peak) / rate, amplitude});
  }
  return out;
}

}  // namespace saferoute::eda
