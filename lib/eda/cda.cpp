#include "eda/cda.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>
#include <tuple>

#include "eda/filters.hpp"
#include "eda/scr.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/ranges.hpp"
#include "model/parallel.hpp"
#include "signal/bateman.hpp"
#include "signal/resample.hpp"
#include "signal/statistics.hpp"

namespace saferoute::eda {

SmoothedDerivatives::SmoothedDerivatives(const std::vector<double>& x, double rate, double sd_s)
    : value(gaussian_filter(x, rate, sd_s, 0)),
      first(gaussian_filter(x, rate, sd_s, 1)),
      second(gaussian_filter(x, rate, sd_s, 2)) {}

std::vector<double> SmoothedDerivatives::driver(double tau1, double tau2) const {
  std::vector<double> d(value.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    d[i] = value[i] + (tau1 + tau2) * first[i] + tau1 * tau2 * second[i];
  return d;
}

std::vector<double> deconvolve(const std::vector<double>& sc, double rate, double tau1, double tau2,
                               double sd_s) {
  return SmoothedDerivatives(sc, rate, sd_s).driver(tau1, tau2);
}

namespace {

constexpr int kLoweringPasses = 3;
constexpr double kFitTolerance = 1e-4;  // relative spread of the simplex at which a start stops

// The samples strictly inside an impulse: between the local minima around every local
// maximum that rises above at least one of them by `threshold`. The troughs themselves are
// inter-impulse samples, so a run of back-to-back impulses still leaves its troughs for the
// tonic estimate.
std::vector<bool> impulse_mask(const std::vector<double>& d, double threshold) {
  std::vector<bool> in(d.size(), false);
  std::size_t i = 1;
  while (i + 1 < d.size()) {
    if (!(d[i] > d[i - 1] && d[i] >= d[i + 1])) {
      ++i;
      continue;
    }
    const auto [left, right] = falling_away(d, i, -INFINITY);
    if (d[i] - std::min(d[left], d[right]) > threshold)
      std::fill(in.begin() + static_cast<long>(left) + 1, in.begin() + static_cast<long>(right),
                true);
    i = right;
  }
  return in;
}

double mean(const std::vector<double>& x) {
  return signal::mean_and_sd(x).mean;
}

double median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + static_cast<long>(x.size() / 2), x.end());
  return x[x.size() / 2];
}

// The tonic driver: on knots every grid_s (and one at the end), the mean of the
// inter-impulse driver within the window around each knot (the window's median if it holds
// fewer than 3 such samples), never above the data, joined by pchip; then, in up to
// kLoweringPasses passes, both knots of every interval where the tonic's convolution rises
// above the data are lowered by the largest excess there. `floor_uS` is the data: the
// lowest input sample around each analysis sample.
std::vector<double> tonic_driver(const std::vector<double>& floor_uS, const std::vector<double>& d,
                                 double rate, double tau1, double tau2, double threshold,
                                 const CdaOptions& o) {
  const std::vector<bool> impulse = impulse_mask(d, threshold);
  const double duration = static_cast<double>(d.size() - 1) / rate;
  const auto index = [&](double t) {
    return std::min(d.size() - 1, static_cast<std::size_t>(std::max(0.0, std::round(t * rate))));
  };
  std::vector<double> knots;
  for (double t = 0.0; t < duration; t += o.tonic_grid_s) knots.push_back(t);
  if (duration - knots.back() < 1e-9) knots.pop_back();
  knots.push_back(duration);
  std::vector<double> values;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    // +-window/2 around the knot; the first and last knots look one window inwards instead
    // and leave out the outer second, where the driver carries the recording's edges.
    double from = knots[k] - o.tonic_window_s / 2, to = knots[k] + o.tonic_window_s / 2;
    if (k == 0) std::tie(from, to) = std::pair{1.0, o.tonic_window_s};
    if (k + 1 == knots.size())
      std::tie(from, to) = std::pair{duration - o.tonic_window_s, duration - 1.0};
    std::vector<double> quiet, all;
    for (std::size_t i = index(from); i <= index(to); ++i) {
      all.push_back(d[i]);
      if (!impulse[i]) quiet.push_back(d[i]);
    }
    values.push_back(
        std::min(quiet.size() > 2 ? mean(quiet) : median(all), floor_uS[index(knots[k])]));
  }
  std::vector<double> t(d.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / rate;
  std::vector<double> tonic = pchip(knots, values, t);
  for (int pass = 0; pass < kLoweringPasses; ++pass) {
    const std::vector<double> level =
        signal::bateman_convolve(tonic, 1.0 / rate, tau1, tau2, signal::BatemanStart::in_steady);
    std::vector<double> lower(knots.size(), 0.0);
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      double excess = 0.0;
      for (std::size_t i = index(knots[k]); i <= index(knots[k + 1]); ++i)
        excess = std::max(excess, level[i] - floor_uS[i]);
      lower[k] = std::max(lower[k], excess);
      lower[k + 1] = std::max(lower[k + 1], excess);
    }
    if (*std::max_element(lower.begin(), lower.end()) <= 0.0) break;
    for (std::size_t k = 0; k < knots.size(); ++k) values[k] -= lower[k];
    tonic = pchip(knots, values, t);
  }
  return tonic;
}

Criteria criteria_of(const std::vector<double>& phasic, double rate) {
  Criteria c;
  const double peak = *std::max_element(phasic.begin(), phasic.end());
  const double threshold = std::max(0.01, 0.05 * peak);
  double run = 0.0, squares = 0.0, negative = 0.0;
  for (double p : phasic) {
    if (std::abs(p) > threshold) {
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

// The signal at the analysis rate, and the lowest input sample around each of its samples:
// the tonic must stay below the data, noise dips included, not only below its smoothed copy.
struct AnalysisSignal {
  std::vector<double> sc, floor;
  double rate;
};

// ... and its smoothed derivatives, which do not depend on tau: computed once for a fit.
struct Analysed {
  AnalysisSignal signal;
  SmoothedDerivatives derivatives;
};

AnalysisSignal analysis_signal(const std::vector<double>& sc, double rate_hz, double rate) {
  if (rate >= rate_hz) return {sc, sc, rate_hz};
  AnalysisSignal a{resample(sc, rate_hz, rate), {}, rate};
  a.floor.resize(a.sc.size());
  const double half = 0.5 * rate_hz / rate;  // input samples on each side
  for (std::size_t k = 0; k < a.sc.size(); ++k) {
    const double centre = static_cast<double>(k) * rate_hz / rate;
    const auto lo = static_cast<std::size_t>(std::max(0.0, std::ceil(centre - half)));
    const auto hi = std::min(sc.size() - 1, static_cast<std::size_t>(centre + half));
    a.floor[k] = *std::min_element(sc.begin() + static_cast<long>(lo),
                                   sc.begin() + static_cast<long>(hi) + 1);
  }
  return a;
}

Analysis analyse(const Analysed& s, double tau1, double tau2, const CdaOptions& o) {
  Analysis a;
  const double rate = s.signal.rate;
  a.driver = s.derivatives.driver(tau1, tau2);
  a.tonic = tonic_driver(s.signal.floor, a.driver, rate, tau1, tau2, o.impulse_threshold, o);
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
    if (std::abs(fx[worst] - fx[best]) < kFitTolerance * std::max(1.0, std::abs(fx[best]))) break;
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

std::vector<double> to_input_rate(const std::vector<double>& x, double from_hz, double to_hz,
                                  std::size_t count) {
  std::vector<double> t(x.size()), q(count);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / from_hz;
  for (std::size_t i = 0; i < count; ++i) q[i] = std::min(static_cast<double>(i) / to_hz, t.back());
  return signal::interpolate_linear(t, x, q);
}

}  // namespace

Decomposition cda(const std::vector<double>& sc, double rate_hz, const CdaOptions& options) {
  // The range bounds the work: at 1 Hz or more there are fewer tonic knots than samples.
  io::check_range(io::range::eda_rate, rate_hz, "sampling rate");
  const CdaOptions& o = options;
  for (double v : sc) {
    if (!std::isfinite(v)) io::fail_data("skin conductance has a non-finite value");
  }
  if (static_cast<double>(sc.size()) / rate_hz < cda_minimum_s(o)) {
    io::fail_data("the recording is too short for CDA: at least 3 tonic windows (" +
                  io::format_general(cda_minimum_s(o), 4) + " s) are needed");
  }
  AnalysisSignal signal = analysis_signal(sc, rate_hz, std::min(o.analysis_rate_hz, rate_hz));
  const double rate = signal.rate;
  SmoothedDerivatives derivatives(signal.sc, rate, o.smoothing_sd_s);
  const Analysed low{std::move(signal), std::move(derivatives)};
  // Ledalab's criterion is reported for every decomposition, and may also be the fit's.
  const LedalabEvaluator ledalab_of(sc, rate_hz);
  Decomposition out;
  out.tau1_s = o.tau1_s;
  out.tau2_s = o.tau2_s;
  std::optional<LedalabCriterion> chosen;  // Ledalab's criterion at the tau chosen, if known
  if (o.fit_tau) {
    // Ledalab's optimiser works on its decimated copy; each start's optimum is then judged
    // by the full-rate criterion Ledalab reports.
    const bool ledalab = o.criterion == FitCriterion::ledalab;
    const auto cost = [&](double t1, double t2) {
      return ledalab ? ledalab_of(t1, t2, false).decimated_compound
                     : analyse(low, t1, t2, o).criteria.compound();
    };
    const auto judge = [&](const Fit& f, std::optional<LedalabCriterion>& full) {
      if (!ledalab) return f.cost;
      full = ledalab_of(f.tau1, f.tau2);
      return full->compound();
    };
    // The criterion is rough (it counts runs), so Nelder-Mead starts from the given tau and
    // from the best three points of a coarse grid over plausible responses.
    std::vector<Fit> grid;
    for (double t1 : {0.25, 0.5, 1.0, 2.0}) {
      for (double t2 : {1.5, 2.5, 4.0, 6.0, 10.0}) {
        if (t1 < t2) grid.push_back({t1, t2, 0.0});
      }
    }
    model::run_lanes(grid.size(), o.threads,
                     [&](std::size_t i) { grid[i].cost = cost(grid[i].tau1, grid[i].tau2); });
    out.evaluations += static_cast<int>(grid.size());
    std::sort(grid.begin(), grid.end(), [](const Fit& a, const Fit& b) { return a.cost < b.cost; });
    grid.resize(3);
    grid.push_back({o.tau1_s, o.tau2_s, 0.0});
    // Ledalab's own starts (deconv_optimize), so that its local optima are among those
    // judged.
    if (ledalab) {
      for (const auto& [t1, t2] : std::initializer_list<std::pair<double, double>>{
               {1, 2}, {1, 6}, {1, 8}, {0.5, 2}, {0.5, 4}, {0.5, 6}, {0.5, 8}})
        grid.push_back({t1, t2, 0.0});
    }
    // Every start on its own lane, its optimum judged there too (so that the judging fills
    // the lanes that finish first); then of the distinct optima (to 1e-4 s), in start
    // order, the first best is kept: the same choice as one start after the other.
    std::vector<Fit> fits(grid.size());
    std::vector<int> evaluations(grid.size(), 0);
    std::vector<double> judged(grid.size());
    std::vector<std::optional<LedalabCriterion>> full(grid.size());
    model::run_lanes(grid.size(), o.threads, [&](std::size_t i) {
      fits[i] = nelder_mead(cost, grid[i].tau1, grid[i].tau2, evaluations[i]);
      judged[i] = judge(fits[i], full[i]);
    });
    std::vector<std::size_t> distinct;
    std::size_t first_best = 0;
    for (std::size_t i = 0; i < fits.size(); ++i) {
      out.evaluations += evaluations[i];
      const bool seen = std::any_of(distinct.begin(), distinct.end(), [&](std::size_t j) {
        return std::abs(fits[j].tau1 - fits[i].tau1) < 1e-4 &&
               std::abs(fits[j].tau2 - fits[i].tau2) < 1e-4;
      });
      if (seen) continue;
      distinct.push_back(i);
      if (judged[i] < judged[first_best]) first_best = i;
    }
    const Fit best =
        judged[first_best] < INFINITY ? fits[first_best] : Fit{o.tau1_s, o.tau2_s, INFINITY};
    out.tau1_s = best.tau1;
    out.tau2_s = best.tau2;
    if (judged[first_best] < INFINITY) chosen = full[first_best];
  }
  // The final decomposition uses the tau that was chosen (not the last one tried).
  const Analysis a = analyse(low, out.tau1_s, out.tau2_s, o);
  out.criteria = a.criteria;
  out.ledalab = chosen ? *chosen : ledalab_of(out.tau1_s, out.tau2_s);
  out.scrs = find_scrs(a.phasic_driver, rate, out.tau1_s, out.tau2_s, o.scr);
  out.tonic_driver = to_input_rate(a.tonic, rate, rate_hz, sc.size());
  out.driver = to_input_rate(a.phasic_driver, rate, rate_hz, sc.size());
  out.tonic_uS = signal::bateman_convolve(out.tonic_driver, 1.0 / rate_hz, out.tau1_s, out.tau2_s,
                                          signal::BatemanStart::in_steady);
  out.phasic_uS.resize(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) out.phasic_uS[i] = sc[i] - out.tonic_uS[i];
  return out;
}

}  // namespace saferoute::eda
