#include "eda/cda.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>

#include "eda/filters.hpp"
#include "io/error.hpp"
#include "signal/resample.hpp"

namespace saferoute::eda {

std::vector<double> deconvolve(const std::vector<double>& sc, double rate, double tau1, double tau2,
                               double sd_s) {
  const std::vector<double> s0 = gaussian_filter(sc, rate, sd_s, 0);
  const std::vector<double> s1 = gaussian_filter(sc, rate, sd_s, 1);
  const std::vector<double> s2 = gaussian_filter(sc, rate, sd_s, 2);
  std::vector<double> d(sc.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    d[i] = s0[i] + (tau1 + tau2) * s1[i] + tau1 * tau2 * s2[i];
  return d;
}

namespace {

// Samples that belong to an impulse: from the minimum before each driver peak higher than
// its surroundings by `threshold` to the minimum after it.
std::vector<bool> impulse_mask(const std::vector<double>& d, double threshold) {
  std::vector<bool> in(d.size(), false);
  std::size_t i = 1;
  while (i + 1 < d.size()) {
    if (!(d[i] > d[i - 1] && d[i] >= d[i + 1])) {
      ++i;
      continue;
    }
    std::size_t left = i, right = i;
    while (left > 0 && d[left - 1] <= d[left]) --left;
    while (right + 1 < d.size() && d[right + 1] <= d[right]) ++right;
    if (d[i] - std::max(d[left], d[right]) >= threshold)
      std::fill(in.begin() + left, in.begin() + right + 1, true);
    i = right + 1;
  }
  return in;
}

// The tonic driver: on knots every grid_s, the mean of the inter-impulse driver within
// the window around each knot (the window's minimum if it has none), joined by pchip, then
// lowered wherever its convolution would rise above SC.
std::vector<double> tonic_driver(const std::vector<double>& sc, const std::vector<double>& d,
                                 double rate, double tau1, double tau2, const CdaOptions& o) {
  const std::vector<bool> impulse = impulse_mask(d, o.impulse_threshold);
  const double duration = static_cast<double>(d.size() - 1) / rate;
  std::vector<double> knots, values;
  for (double t = 0.0; t < duration + o.tonic_grid_s; t += o.tonic_grid_s) {
    const double at = std::min(t, duration);
    const auto lo = static_cast<std::size_t>(std::max(0.0, (at - o.tonic_window_s / 2) * rate));
    const auto hi =
        std::min(d.size(), static_cast<std::size_t>((at + o.tonic_window_s / 2) * rate) + 1);
    std::vector<double> quiet;
    double lowest = INFINITY;
    for (std::size_t i = lo; i < hi; ++i) {
      lowest = std::min(lowest, d[i]);
      if (!impulse[i]) quiet.push_back(d[i]);
    }
    double v = lowest;
    if (!quiet.empty()) {
      // The mean (not the median): 0.064 against 0.097 uS RMS from Ledalab's tonic on A.
      v = std::accumulate(quiet.begin(), quiet.end(), 0.0) / static_cast<double>(quiet.size());
    }
    knots.push_back(at);
    values.push_back(v);
    if (at >= duration) break;
  }
  std::vector<double> t(d.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / rate;
  std::vector<double> tonic;
  for (int pass = 0; pass < 5; ++pass) {
    tonic = pchip(knots, values, t);
    const std::vector<double> level = bateman_convolve(tonic, rate, tau1, tau2);
    bool lowered = false;
    for (std::size_t k = 0; k < knots.size(); ++k) {
      const auto lo =
          static_cast<std::size_t>(std::max(0.0, (knots[k] - o.tonic_grid_s / 2) * rate));
      const auto hi =
          std::min(d.size(), static_cast<std::size_t>((knots[k] + o.tonic_grid_s / 2) * rate) + 1);
      double excess = 0.0;
      for (std::size_t i = lo; i < hi; ++i) excess = std::max(excess, level[i] - sc[i]);
      if (excess > 1e-9) {
        values[k] -= excess;
        lowered = true;
      }
    }
    if (!lowered) break;
  }
  return tonic;
}

Criteria criteria_of(const std::vector<double>& phasic, double rate) {
  Criteria c;
  const double peak = *std::max_element(phasic.begin(), phasic.end());
  const double threshold = 0.05 * std::max(peak, 1e-12);
  double run = 0.0, squares = 0.0, negative = 0.0;
  for (double p : phasic) {
    if (p > threshold) {
      run += 1.0 / rate;
    } else {
      squares += run * run;
      run = 0.0;
    }
    if (p < 0.0) negative += p * p;
  }
  squares += run * run;
  const double duration = static_cast<double>(phasic.size()) / rate;
  c.indistinctness = squares / duration;
  c.negativity = std::sqrt(negative / static_cast<double>(phasic.size()));
  return c;
}

struct Analysis {
  std::vector<double> driver, tonic, phasic_driver;
  Criteria criteria;
};

Analysis analyse(const std::vector<double>& sc, double rate, double tau1, double tau2,
                 const CdaOptions& o) {
  Analysis a;
  a.driver = deconvolve(sc, rate, tau1, tau2, o.smoothing_sd_s);
  a.tonic = tonic_driver(sc, a.driver, rate, tau1, tau2, o);
  a.phasic_driver.resize(a.driver.size());
  for (std::size_t i = 0; i < a.driver.size(); ++i) a.phasic_driver[i] = a.driver[i] - a.tonic[i];
  a.criteria = criteria_of(a.phasic_driver, rate);
  return a;
}

// Nelder-Mead on (tau1, tau2) within 0.05 <= tau1 < tau2, tau1 <= 10, tau2 <= 20 (outside:
// an infinite cost), from one start.
struct Fit {
  double tau1, tau2, cost;
};
Fit nelder_mead(const std::function<double(double, double)>& cost, double tau1, double tau2,
                int& evaluations) {
  const auto f = [&](const std::array<double, 2>& p) -> double {
    ++evaluations;
    if (!(p[0] >= 0.05 && p[0] < p[1] && p[0] <= 10.0 && p[1] <= 20.0)) return INFINITY;
    return cost(p[0], p[1]);
  };
  std::array<std::array<double, 2>, 3> x = {{{tau1, tau2}, {tau1 * 1.3, tau2}, {tau1, tau2 * 1.3}}};
  std::array<double, 3> fx;
  for (int i = 0; i < 3; ++i) fx[i] = f(x[i]);
  for (int iteration = 0; iteration < 120; ++iteration) {
    std::array<int, 3> order = {0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return fx[a] < fx[b]; });
    const int best = order[0], middle = order[1], worst = order[2];
    if (std::abs(fx[worst] - fx[best]) < 1e-7 * std::max(1.0, std::abs(fx[best]))) break;
    std::array<double, 2> centre;
    for (int k = 0; k < 2; ++k) centre[k] = (x[best][k] + x[middle][k]) / 2.0;
    const auto along = [&](double s) {
      return std::array<double, 2>{centre[0] + s * (x[worst][0] - centre[0]),
                                   centre[1] + s * (x[worst][1] - centre[1])};
    };
    const auto reflected = along(-1.0);
    const double fr = f(reflected);
    if (fr < fx[best]) {
      const auto expanded = along(-2.0);
      const double fe = f(expanded);
      x[worst] = fe < fr ? expanded : reflected;
      fx[worst] = std::min(fe, fr);
    } else if (fr < fx[middle]) {
      x[worst] = reflected;
      fx[worst] = fr;
    } else {
      const auto contracted = along(0.5);
      const double fc = f(contracted);
      if (fc < fx[worst]) {
        x[worst] = contracted;
        fx[worst] = fc;
      } else {  // shrink towards the best
        for (int i : {middle, worst}) {
          for (int k = 0; k < 2; ++k) x[i][k] = (x[i][k] + x[best][k]) / 2.0;
          fx[i] = f(x[i]);
        }
      }
    }
  }
  const int best = static_cast<int>(std::min_element(fx.begin(), fx.end()) - fx.begin());
  return {x[best][0], x[best][1], fx[best]};
}

std::vector<Scr> impulses(const std::vector<double>& phasic, double rate, double threshold) {
  std::vector<Scr> out;
  std::size_t i = 1;
  while (i + 1 < phasic.size()) {
    if (!(phasic[i] > phasic[i - 1] && phasic[i] >= phasic[i + 1]) || phasic[i] < threshold) {
      ++i;
      continue;
    }
    std::size_t left = i, right = i;
    while (left > 0 && phasic[left - 1] <= phasic[left] && phasic[left - 1] > 0.0) --left;
    while (right + 1 < phasic.size() && phasic[right + 1] <= phasic[right] &&
           phasic[right + 1] > 0.0)
      ++right;
    double area = 0.0;
    for (std::size_t k = left; k <= right; ++k) area += std::max(0.0, phasic[k]) / rate;
    out.push_back({static_cast<double>(left) / rate, static_cast<double>(i) / rate, area});
    i = right + 1;
  }
  return out;
}

std::vector<double> to_input_rate(const std::vector<double>& x, double from_hz, double to_hz,
                                  std::size_t count) {
  std::vector<double> t(x.size()), q(count);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / from_hz;
  for (std::size_t i = 0; i < count; ++i) q[i] = std::min(static_cast<double>(i) / to_hz, t.back());
  return signal::interpolate_linear(t, x, q);
}

}  // namespace

Decomposition cda(const std::vector<double>& sc, double rate_hz, const CdaOptions& o) {
  if (!(rate_hz > 0.0)) io::fail_data("the sampling rate must be positive");
  for (double v : sc) {
    if (!std::isfinite(v)) io::fail_data("skin conductance has a non-finite value");
  }
  if (static_cast<double>(sc.size()) / rate_hz < 3.0 * o.tonic_window_s) {
    io::fail_data("the recording is too short for CDA: at least 3 tonic windows (" +
                  std::to_string(static_cast<int>(3 * o.tonic_window_s)) + " s) are needed");
  }
  const double rate = std::min(o.analysis_rate_hz, rate_hz);
  const std::vector<double> low = rate < rate_hz ? resample(sc, rate_hz, rate) : sc;
  Decomposition out;
  out.tau1_s = o.tau1_s;
  out.tau2_s = o.tau2_s;
  if (o.fit_tau) {
    const auto cost = [&](double t1, double t2) {
      return analyse(low, rate, t1, t2, o).criteria.compound();
    };
    Fit best{o.tau1_s, o.tau2_s, INFINITY};
    for (const auto& [t1, t2] :
         {std::pair{o.tau1_s, o.tau2_s}, std::pair{0.5, 2.0}, std::pair{2.0, 8.0}}) {
      const Fit fit = nelder_mead(cost, t1, t2, out.evaluations);
      if (fit.cost < best.cost) best = fit;
    }
    out.tau1_s = best.tau1;
    out.tau2_s = best.tau2;
  }
  // The final decomposition uses the tau that was chosen (not the last one tried).
  const Analysis a = analyse(low, rate, out.tau1_s, out.tau2_s, o);
  out.criteria = a.criteria;
  out.scrs = impulses(a.phasic_driver, rate, o.impulse_threshold);
  out.tonic_driver = to_input_rate(a.tonic, rate, rate_hz, sc.size());
  out.driver = to_input_rate(a.phasic_driver, rate, rate_hz, sc.size());
  out.tonic_uS = bateman_convolve(out.tonic_driver, rate_hz, out.tau1_s, out.tau2_s);
  out.phasic_uS.resize(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) out.phasic_uS[i] = sc[i] - out.tonic_uS[i];
  return out;
}

}  // namespace saferoute::eda
