// lib/eda: filters, CDA, cvxEDA, the high-pass split and event measures, checked against
// analytic results, the simulator's ground truth, and Ledalab's and cvxEDA's own output on
// two real recordings (tests/data/eda, see its README).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "eda/artefacts.hpp"
#include "eda/cda.hpp"
#include "eda/compare.hpp"
#include "eda/cvx.hpp"
#include "eda/events.hpp"
#include "eda/filters.hpp"
#include "eda/fixed_lag.hpp"
#include "eda/highpass.hpp"
#include "eda/ledalab.hpp"
#include "eda/plausibility.hpp"
#include "eda/process.hpp"
#include "eda/recording.hpp"
#include "eda/text_export.hpp"
#include "eda/units.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "random/random.hpp"
#include "signal/bateman.hpp"
#include "sim/participant.hpp"
#include "support.hpp"

using namespace saferoute;
using namespace saferoute::eda;

namespace {

const std::string kData = std::string(SAFEROUTE_SOURCE_DIR) + "/tests/data/eda/";

std::vector<double> steady_bateman(const std::vector<double>& x, double rate, double tau1,
                                   double tau2) {
  return signal::bateman_convolve(x, 1.0 / rate, tau1, tau2, signal::BatemanStart::in_steady);
}

std::vector<double> head(std::vector<double> x, std::size_t n) {
  x.resize(std::min(x.size(), n));
  return x;
}

// A synthetic recording that meets CDA's assumptions: a slow tonic plus a sparse train of
// short driver bursts, through the unit-area Bateman response.
struct Synthetic {
  double rate = 20.0, tau1 = 0.75, tau2 = 2.0;
  std::vector<double> sc, driver, tonic, impulse_s;
};
Synthetic synthetic_recording(std::uint64_t seed) {
  Synthetic s;
  Rng rng(seed);
  const std::size_t n = static_cast<std::size_t>(600 * s.rate);
  std::vector<double> tonic_driver(n);
  s.driver.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / s.rate;
    tonic_driver[i] = 3.0 + 0.2 * std::sin(2.0 * M_PI * t / 240.0);
  }
  for (double t = rng.exponential(15.0); t < 590.0; t += 2.0 + rng.exponential(13.0)) {
    s.impulse_s.push_back(t);
    const double area = rng.uniform(0.1, 1.0), width = 0.15;  // uS, s
    for (std::size_t i = 0; i < n; ++i) {
      const double u = (static_cast<double>(i) / s.rate - t) / width;
      if (std::abs(u) < 5.0)
        s.driver[i] += area * std::exp(-0.5 * u * u) / (width * std::sqrt(2.0 * M_PI));
    }
  }
  std::vector<double> total(n);
  for (std::size_t i = 0; i < n; ++i) total[i] = tonic_driver[i] + s.driver[i];
  s.sc = steady_bateman(total, s.rate, s.tau1, s.tau2);
  s.tonic = steady_bateman(tonic_driver, s.rate, s.tau1, s.tau2);
  for (double& v : s.sc) v += 0.002 * rng.normal();
  return s;
}

sim::ParticipantRecording simulated_participant(double rate_hz) {
  sim::SimulationParameters p;
  p.eda.rate_hz = rate_hz;
  return sim::simulate_participant(p, sim::make_flights(p), 2024, 0, "P01");
}

struct RealRecording {
  std::string name;
  std::vector<double> sc;
  std::vector<double> ledalab_driver, ledalab_tonic;  // at 10 Hz, from the _fixtau run
  io::Json reference;
};
RealRecording real_recording(const std::string& name) {
  RealRecording r{name, {}, {}, {}, {}};
  const std::string stem = name == "A" ? "A_eventrelated" : "B_resting";
  r.sc = io::CsvTable::read(kData + stem + "_100hz.csv").numbers("sc_uS");
  const io::CsvTable ledalab = io::CsvTable::read(kData + "ledalab_" + name + "_fixtau_10hz.csv");
  r.ledalab_driver = ledalab.numbers("driver");
  r.ledalab_tonic = ledalab.numbers("tonic_uS");
  r.reference = io::read_json(kData + "reference.json")[name];
  return r;
}

}  // namespace

TEST_CASE("Gaussian smoothing keeps polynomials and gives their derivatives", "[eda]") {
  const double rate = 50.0;
  std::vector<double> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    x[i] = 1.0 + 0.5 * t + 0.25 * t * t;
  }
  const auto s0 = gaussian_filter(x, rate, 0.2, 0), s1 = gaussian_filter(x, rate, 0.2, 1),
             s2 = gaussian_filter(x, rate, 0.2, 2);
  for (std::size_t i = 100; i < 900; i += 50) {
    const double t = static_cast<double>(i) / rate;
    // Smoothing a parabola by a Gaussian of s.d. sd adds 0.25 sd^2 x 2 / 2.
    CHECK(s0[i] == Approx(x[i] + 0.25 * 0.04).epsilon(1e-6));
    CHECK(s1[i] == Approx(0.5 + 0.5 * t).epsilon(1e-4));  // sampled kernel: gain 1 - 1e-5
    CHECK(s2[i] == Approx(0.5).epsilon(1e-3));
  }
}

TEST_CASE("Resampling keeps the band and suppresses what would alias", "[eda]") {
  const double from = 100.0, to = 10.0;
  const auto sine = [&](double f) {
    std::vector<double> x(6000);
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = std::sin(2 * M_PI * f * static_cast<double>(i) / from);
    return x;
  };
  const auto amplitude = [](const std::vector<double>& y) {
    double peak = 0.0;
    for (std::size_t i = y.size() / 4; i < 3 * y.size() / 4; ++i)
      peak = std::max(peak, std::abs(y[i]));
    return peak;
  };
  CHECK(resample(sine(0.5), from, to).size() == 600);
  // A Gaussian anti-alias filter at -40 dB at 5 Hz passes 0.5 Hz at exp(-4.6 / 100) = 0.955.
  CHECK(amplitude(resample(sine(0.5), from, to)) > 0.95);
  CHECK(amplitude(resample(sine(5.0), from, to)) < 0.01);   // at the new Nyquist: -40 dB
  CHECK(amplitude(resample(sine(12.0), from, to)) < 0.01);  // would alias to 2 Hz
  CHECK(resample(sine(0.5), from, 7.3).size() == 438);      // any ratio
}

TEST_CASE("The Bateman response has unit area, and CDA's deconvolution inverts it", "[eda]") {
  const double rate = 50.0, tau1 = 0.7, tau2 = 2.5;
  std::vector<double> driver(4000, 0.2);
  for (std::size_t i = 500; i < 520; ++i) driver[i] += 2.0;
  for (std::size_t i = 1500; i < 1510; ++i) driver[i] += 4.0;
  const std::vector<double> sc = steady_bateman(driver, rate, tau1, tau2);
  CHECK(sc.front() == Approx(0.2));
  CHECK(std::accumulate(sc.begin(), sc.end(), 0.0) ==
        Approx(std::accumulate(driver.begin(), driver.end(), 0.0)).epsilon(1e-3));
  // deconvolve = (1 + tau1 D)(1 + tau2 D)(G * x) recovers G * driver. The recursion holds
  // x[i] over the step that ends at t_i, so what it recovers at t_i is the input half a step
  // later: G * (x[i] + x[i + 1]) / 2.
  const std::vector<double> back = deconvolve(sc, rate, tau1, tau2, 0.2);
  std::vector<double> shifted(driver.size());
  for (std::size_t i = 0; i < driver.size(); ++i)
    shifted[i] = 0.5 * (driver[i] + driver[std::min(i + 1, driver.size() - 1)]);
  const std::vector<double> expected = gaussian_filter(shifted, rate, 0.2, 0);
  double worst = 0.0;
  for (std::size_t i = 100; i + 100 < driver.size(); ++i)
    worst = std::max(worst, std::abs(back[i] - expected[i]));
  CHECK(worst < 0.005);  // of a driver whose bursts reach 4.2 uS/s
}

TEST_CASE("pchip passes through its knots without overshoot", "[eda]") {
  const std::vector<double> kt = {0, 1, 2, 3, 4}, kv = {0, 0, 1, 1, 3};
  std::vector<double> q;
  for (double t = -0.5; t <= 4.5; t += 0.01) q.push_back(t);
  const std::vector<double> v = pchip(kt, kv, q);
  for (std::size_t i = 1; i < v.size(); ++i) CHECK(v[i] >= v[i - 1] - 1e-12);  // monotone data
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (q[i] >= 1.0 && q[i] <= 3.0) CHECK(v[i] <= 1.0 + 1e-12);
  }
  CHECK(pchip(kt, kv, kt) == kv);
}

TEST_CASE("pchip gives each query the same value in any order of the queries", "[eda]") {
  // Sorted queries are evaluated interval by interval, others one by one.
  const std::vector<double> kt = {0, 0.7, 2, 3.5, 4}, kv = {1, 0, 2, 2.5, -1};
  std::vector<double> sorted;
  for (double t = -1.0; t <= 5.0; t += 0.013) sorted.push_back(t);
  sorted.push_back(2.0);  // a query on a knot, out of order: the list is then unsorted
  std::vector<double> shuffled = sorted;
  std::reverse(shuffled.begin(), shuffled.end());
  for (bool extrapolate : {false, true}) {
    const std::vector<double> forward =
        pchip(kt, kv, std::span<const double>(sorted.data(), sorted.size() - 1),
              PchipEnds::three_point, extrapolate);
    const std::vector<double> backward =
        pchip(kt, kv, shuffled, PchipEnds::three_point, extrapolate);
    for (std::size_t i = 0; i + 1 < sorted.size(); ++i)
      CHECK(forward[i] == backward[sorted.size() - 1 - i]);
    CHECK(backward[0] == 2.0);
  }
}

// The time of the response's peak, tau1 tau2 ln(tau2 / tau1) / (tau2 - tau1).
double peak_time(double tau1, double tau2) {
  return std::abs(tau2 - tau1) < 1e-9 ? tau1 : tau1 * tau2 * std::log(tau2 / tau1) / (tau2 - tau1);
}

TEST_CASE("CDA's fit recovers the response and the driver when its assumptions hold",
          "[eda][cda]") {
  const Synthetic s = synthetic_recording(7);
  const Decomposition d = cda(s.sc, s.rate, CdaOptions{});
  INFO("tau " << d.tau1_s << ", " << d.tau2_s << "; " << d.scrs.size() << " SCRs, "
              << s.impulse_s.size() << " impulses");
  // The criterion does not single out the pair (tau1, tau2): along a ridge of responses
  // with the same peak time the compound error barely changes, and noise picks the point
  // (here (0.75, 2.0) scores 0.135 and (1.15, 1.16) 0.124). What it does recover is the
  // response's peak time, and with it the driver.
  CHECK(peak_time(d.tau1_s, d.tau2_s) == Approx(peak_time(s.tau1, s.tau2)).epsilon(0.15));
  CHECK(correlation(at_10hz(d.driver, s.rate), at_10hz(s.driver, s.rate)) >= 0.9);
  CHECK(rms_difference(d.tonic_uS, s.tonic) <= 0.1);
  // Every impulse has an SCR that peaks within 0.3 s of it (about one s.d. of the burst
  // smoothed by the 0.2 s Gaussian; onsets are less sharp, set by where noise turns).
  for (double t : s.impulse_s) {
    INFO("impulse at " << t << " s");
    CHECK(std::any_of(d.scrs.begin(), d.scrs.end(), [&](const Scr& r) {
      return std::abs(r.peak_s - t) <= 0.3 && r.amplitude_uS >= 0.01;
    }));
  }
}

TEST_CASE("CDA's output is the decomposition at the tau it chose", "[eda][cda]") {
  // Ledalab's batch mode builds the final tonic from the last tau its optimiser tried.
  const Synthetic s = synthetic_recording(11);
  const Decomposition fitted = cda(s.sc, s.rate, CdaOptions{});
  CdaOptions again;
  again.fit_tau = false;
  again.tau1_s = fitted.tau1_s;
  again.tau2_s = fitted.tau2_s;
  const Decomposition fixed = cda(s.sc, s.rate, again);
  CHECK(fitted.evaluations > 20);
  CHECK(fixed.tonic_uS == fitted.tonic_uS);
  CHECK(fixed.driver == fitted.driver);
  CHECK(fixed.criteria.compound() == fitted.criteria.compound());
}

TEST_CASE("CDA on the simulator's recording at 32 Hz, 1000 Hz and a non-integer rate",
          "[eda][cda][truth]") {
  for (const double rate : {32.0, 1000.0, 30.3}) {
    const sim::ParticipantRecording p = simulated_participant(rate);
    CdaOptions o;
    o.fit_tau = false;
    o.tau1_s = 0.75;
    o.tau2_s = 2.0;
    const Decomposition d = cda(p.sc_uS, rate, o);
    const double r = correlation(at_10hz(d.driver, rate), at_10hz(p.driver_true, rate));
    const double tonic = rms_difference(d.tonic_uS, p.tonic_true);
    INFO(rate << " Hz: r " << r << ", tonic RMS " << tonic << " uS");
    CHECK(r >= 0.9);
    CHECK(tonic <= 0.1);
  }
}

TEST_CASE("CDA agrees with Ledalab given Ledalab's tau", "[eda][cda][ledalab]") {
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    CdaOptions o;
    o.fit_tau = false;
    o.tau1_s = rec.reference["ledalab"]["tau1_s"].get<double>();
    o.tau2_s = rec.reference["ledalab"]["tau2_s"].get<double>();
    const Decomposition d = cda(rec.sc, 100.0, o);
    // Ledalab's driver ends in an artefact of its deconvolution (up to 24.7 uS/s in B's
    // last 0.5 s): the last second is left out.
    const std::size_t n = rec.ledalab_driver.size() - 10;
    const double r = correlation(head(at_10hz(d.driver, 100.0), n), head(rec.ledalab_driver, n));
    const double tonic =
        rms_difference(head(at_10hz(d.tonic_uS, 100.0), n), head(rec.ledalab_tonic, n));
    INFO(name << ": driver r " << r << ", tonic RMS " << tonic << " uS");
    CHECK(r >= 0.98);
    CHECK(tonic <= 0.05);
  }
}

TEST_CASE("CDA's fitted tau scores no worse than Ledalab's tau on either criterion",
          "[eda][cda][ledalab]") {
  // By default by Ledalab's own (its implementation is checked against Ledalab's printed
  // values above); with --criterion analysis by the tool's own.
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    const double tau1 = rec.reference["ledalab"]["tau1_s"].get<double>(),
                 tau2 = rec.reference["ledalab"]["tau2_s"].get<double>();
    const Decomposition fitted = cda(rec.sc, 100.0, CdaOptions{});
    const double ledalab = ledalab_criterion(rec.sc, 100.0, tau1, tau2).compound();
    INFO(name << ": fitted " << fitted.tau1_s << ", " << fitted.tau2_s << " s scores "
              << fitted.ledalab->compound() << " by Ledalab's criterion; Ledalab's tau "
              << ledalab);
    CHECK(fitted.ledalab->compound() <= ledalab);
    CdaOptions own;
    own.criterion = FitCriterion::analysis;
    const Decomposition by_own = cda(rec.sc, 100.0, own);
    CdaOptions at_ledalab = own;
    at_ledalab.fit_tau = false;
    at_ledalab.tau1_s = tau1;
    at_ledalab.tau2_s = tau2;
    CHECK(by_own.criteria.compound() <= cda(rec.sc, 100.0, at_ledalab).criteria.compound());
  }
}

TEST_CASE("cvx reaches cvxEDA's optimum on the real recordings", "[eda][cvx]") {
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    const double mean = rec.reference["cvxeda"]["zscore_mean_uS"].get<double>();
    const double sd = rec.reference["cvxeda"]["zscore_std_uS"].get<double>();
    std::vector<double> z(rec.sc.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = (rec.sc[i] - mean) / sd;
    const CvxSolution s = cvx_solve(z, 100.0, CvxOptions{});
    const double reference = rec.reference["cvxeda"]["objective"].get<double>();
    const double reference_gap = rec.reference["cvxeda"]["solver_gap"].get<double>();
    INFO(name << ": objective " << s.objective << " against " << reference << " (cvxopt's gap "
              << reference_gap << "), " << s.iterations << " iterations, gap " << s.gap);
    REQUIRE(s.converged);
    // Both are within their duality gaps of the true optimum.
    CHECK(std::abs(s.objective - reference) <= reference_gap + s.gap);
    CHECK(s.drift[0] == Approx(rec.reference["cvxeda"]["drift"][0].get<double>()).epsilon(1e-4));
    CHECK(s.drift[1] == Approx(rec.reference["cvxeda"]["drift"][1].get<double>()).epsilon(1e-4));
    for (double p : s.driver) CHECK(p >= -1e-6);
  }
}

TEST_CASE("cvx recovers the simulator's driver and tonic", "[eda][cvx][truth]") {
  const double rate = 32.0;
  const sim::ParticipantRecording p = simulated_participant(rate);
  const Decomposition d = cvx(p.sc_uS, rate, CvxOptions{});
  // The driver is a sparse spike train: compared smoothed like CDA's (0.2 s Gaussian).
  const double r = correlation(at_10hz(gaussian_filter(d.driver, rate, 0.2), rate),
                               at_10hz(p.driver_true, rate));
  const double tonic = rms_difference(d.tonic_uS, p.tonic_true);
  INFO("r " << r << ", tonic RMS " << tonic << " uS, " << d.solver_iterations << " iterations");
  CHECK(r >= 0.9);
  CHECK(tonic <= 0.1);
}

TEST_CASE("Every method on the real recordings: finite, tonic below SC, SCRs on SC rises",
          "[eda][ledalab]") {
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    const double rate = 100.0;
    for (const std::string method : {"cda", "cvx", "highpass"}) {
      const Decomposition d = method == "cda"   ? cda(rec.sc, rate, CdaOptions{})
                              : method == "cvx" ? cvx(rec.sc, rate, CvxOptions{})
                                                : highpass(rec.sc, rate, HighpassOptions{});
      INFO(name << " " << method);
      REQUIRE(d.driver.size() == rec.sc.size());
      double above = 0.0;
      // Skipping the first and last 6 s (three decay constants): nothing is known of what
      // came before, and cvxEDA's free initial state settles there.
      const auto edge = static_cast<std::size_t>(6 * rate);
      for (std::size_t i = 0; i < rec.sc.size(); ++i) {
        REQUIRE(std::isfinite(d.driver[i]));
        REQUIRE(std::isfinite(d.tonic_uS[i]));
        REQUIRE(d.phasic_uS[i] == Approx(rec.sc[i] - d.tonic_uS[i]).margin(1e-9));
        if (i >= edge && i + edge < rec.sc.size())
          above = std::max(above, d.tonic_uS[i] - rec.sc[i]);
      }
      // The sensor's noise and quantisation are about 0.01 uS on these recordings (cvx's
      // residual RMS is 0.008 uS on A).
      CHECK(above <= 0.03);
      // Every rise of the (lightly smoothed) SC by 0.05 uS or more, from a trough to the
      // next peak, has an SCR that starts between 1.5 s before the trough and the peak, or
      // whose driver impulse peaks between 0.5 s before the trough and the peak (Ledalab's
      // SCR onset: a rise on the shoulder of a larger response is part of that response's
      // impulse, as in Ledalab's own list: A's rise at 49.75 s, in the impulse peaking at
      // 49.84 s).
      const std::vector<double> smooth = gaussian_filter(rec.sc, rate, 0.2);
      int rises = 0, explained = 0;
      std::size_t trough = 0;
      for (std::size_t i = 1; i + 1 < smooth.size(); ++i) {
        if (smooth[i] <= smooth[i - 1] && smooth[i] < smooth[i + 1]) trough = i;
        if (!(smooth[i] >= smooth[i - 1] && smooth[i] > smooth[i + 1])) continue;
        if (smooth[i] - smooth[trough] < 0.05) continue;
        ++rises;
        const double from = static_cast<double>(trough) / rate - 1.5,
                     to = static_cast<double>(i) / rate;
        const double trough_s = static_cast<double>(trough) / rate;
        explained += std::any_of(d.scrs.begin(), d.scrs.end(), [&](const Scr& s) {
          const bool starts = s.onset_s >= from && s.onset_s <= to;
          const bool peaks = s.peak_s >= trough_s - 0.5 && s.peak_s <= to;
          return (starts || peaks) && s.amplitude_uS >= 0.01;
        });
      }
      INFO(explained << " of " << rises << " SC rises of 0.05 uS or more have an SCR");
      CHECK(rises > 0);
      CHECK(explained == rises);
    }
  }
}

TEST_CASE("Event measures count the SCRs in each window", "[eda][events]") {
  const Synthetic s = synthetic_recording(3);
  Recording r;
  r.sc_uS = s.sc;
  r.rate_hz = s.rate;
  for (std::size_t i = 0; i < s.sc.size(); ++i)
    r.t_s.push_back(100.0 + static_cast<double>(i) / s.rate);
  Decomposition d;
  d.driver.assign(s.sc.size(), 0.0);
  d.tonic_uS.assign(s.sc.size(), 2.0);
  d.scrs = {{10.0, 10.5, 0.2}, {11.0, 11.6, 0.005}, {12.5, 13.0, 0.3}, {20.0, 20.5, 1.0}};
  for (std::size_t i = 220; i < 240; ++i) d.driver[i] = 1.0;  // 11 .. 12 s: 1 uS/s for 1 s
  const auto m = event_measures(r, d, {{108.5, "a"}, {150.0, "b"}}, EventWindow{});
  REQUIRE(m.size() == 2);
  // Ledalab's rule: an SCR is in the window [109.5, 112.5] s by its driver peak (110.5,
  // 111.6, 113.0 s); the 0.005 uS one is below 0.01, the third peaks after the window.
  CHECK(m[0].scr_count == 1);
  CHECK(m[0].latency_s == Approx(2.0));  // the first one's peak
  CHECK(m[0].amplitude_sum_uS == Approx(0.2));
  CHECK(m[0].integrated_driver_uS == Approx(1.0));
  CHECK(m[0].mean_driver_uS_s == Approx(1.0 / 3.0));  // ISCR over the window's 3 s
  CHECK(m[0].max_driver_uS_s == 1.0);
  CHECK(m[0].mean_tonic_uS == 2.0);
  // Global: the mean SC over the window's samples and its largest rise within it.
  double mean = 0.0, rise = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    if (r.t_s[i] < 109.5 - 1e-9 || r.t_s[i] > 112.5 + 1e-9) continue;
    mean += r.sc_uS[i];
    ++count;
    for (std::size_t j = i + 1; j < r.t_s.size() && r.t_s[j] <= 112.5 + 1e-9; ++j)
      rise = std::max(rise, r.sc_uS[j] - r.sc_uS[i]);
  }
  CHECK(m[0].global_mean_uS == Approx(mean / count).epsilon(1e-12));
  CHECK(m[0].global_max_deflection_uS == Approx(rise).epsilon(1e-12));
  CHECK(m[1].scr_count == 0);
  CHECK(std::isnan(m[1].latency_s));
  // An event whose window lies outside the recording is left out (with a warning).
  CHECK(event_measures(r, d, {{800.0, "late"}, {108.5, "a"}}, EventWindow{}).size() == 1);
}

TEST_CASE("The comparison measures", "[eda]") {
  const std::vector<double> a = {1, 2, 3, 4}, b = {2, 4, 6, 8, 99};
  CHECK(correlation(a, b) == Approx(1.0));  // the first min(a, b) samples
  CHECK(correlation(a, {4, 3, 2, 1}) == Approx(-1.0));
  CHECK(rms_difference(a, {1, 2, 3, 6}) == Approx(1.0));
  std::vector<double> x(95);
  std::iota(x.begin(), x.end(), 0.0);
  const std::vector<double> cells = at_10hz(x, 30.0);  // 3 samples per cell, whole cells only
  REQUIRE(cells.size() == 31);
  CHECK(cells[0] == Approx(1.0));
  CHECK(cells[30] == Approx(91.0));
}

TEST_CASE("every method refuses a rate outside its range before any work", "[eda][input]") {
  // At 1e-300 Hz, 3000 samples span 3e303 s: CDA's tonic knots every 10 s would never end.
  const std::vector<double> sc(3000, 2.0);
  for (double rate : {1e-300, 0.5, 2e5}) {
    for (const std::string method : {"cda", "cvx", "highpass"}) {
      const std::string message = testing::error_message([&] {
        if (method == "cda") cda(sc, rate, CdaOptions{});
        if (method == "cvx") cvx(sc, rate, CvxOptions{});
        if (method == "highpass") highpass(sc, rate, HighpassOptions{});
      });
      CHECK_THAT(message, Catch::Contains("is outside the skin-conductance sampling rate range"));
    }
  }
}

TEST_CASE("Ledalab's criterion: its own values for its tau on the real recordings",
          "[eda][ledalab]") {
  // reference.json's fixtau_compound: Ledalab 3.4.9 under Octave, one decomposition at its
  // fitted tau (tests/data/eda/README.md). The recursions instead of Octave's convolutions
  // and its deconv differ by rounding only.
  for (const char* name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    const io::Json& ledalab = rec.reference["ledalab"];
    const LedalabCriterion c = ledalab_criterion(rec.sc, 100.0, ledalab["tau1_s"].get<double>(),
                                                 ledalab["tau2_s"].get<double>());
    INFO(name << ": discreteness " << c.discreteness << ", negativity " << c.negativity);
    CHECK(c.compound() == Approx(ledalab["fixtau_compound"].get<double>()).epsilon(1e-6));
    CHECK(c.analysis_rate_hz == (std::string(name) == "A" ? 10.0 : 5.0));
  }
}

TEST_CASE("the rate from time stamps is the round value they stand for", "[eda]") {
  // t = k / 100 read as decimals is a few 1e-14 off 100 Hz: the fitted tau moved with it.
  for (const double rate : {100.0, 31.25, 1000.0, 4.0}) {
    std::vector<double> t;
    for (int k = 0; k < 15000; ++k) {
      const std::string written = io::format_fixed(k / rate, 6);  // as samples.csv writes it
      t.push_back(std::stod(written));
    }
    CHECK(rate_of(t) == rate);
  }
  // A rate that is not round stays as measured.
  std::vector<double> t;
  for (int k = 0; k < 1000; ++k) t.push_back(k / 99.9993);
  CHECK(rate_of(t) == Approx(99.9993).epsilon(1e-12));
  CHECK(rate_of(t) != 100.0);
}

TEST_CASE("highpass: a driver of non-negative mass, so no window integrates below zero",
          "[eda][highpass]") {
  // Windows of 1 to 4 s after an onset every 2 s over both recordings (before, half of the
  // deconvolved high-pass's mass was its undershoot: ISCR -2.44 uS on a stimulus of A).
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    Recording r;
    r.sc_uS = rec.sc;
    r.rate_hz = 100.0;
    for (std::size_t i = 0; i < rec.sc.size(); ++i) r.t_s.push_back(static_cast<double>(i) / 100.0);
    const Decomposition d = highpass(rec.sc, 100.0, HighpassOptions{});
    CHECK(*std::min_element(d.driver.begin(), d.driver.end()) >= 0.0);
    std::vector<Event> events;
    for (double t = 0.0; t + 5.0 < r.t_s.back(); t += 2.0) events.push_back({t, ""});
    for (const EventMeasures& m : event_measures(r, d, events, EventWindow{}))
      CHECK(m.integrated_driver_uS >= 0.0);
  }
}

TEST_CASE("cvx at 1000 Hz: converges, and its driver is the 100 Hz one's", "[eda][cvx]") {
  // Both real recordings upsampled tenfold by linear interpolation (BIOPAC's default
  // rate); the QP runs at 100 Hz on the anti-aliased signal either way.
  for (const std::string name : {"A", "B"}) {
    const RealRecording rec = real_recording(name);
    std::vector<double> fine;
    for (std::size_t i = 0; i + 1 < rec.sc.size(); ++i)
      for (int k = 0; k < 10; ++k)
        fine.push_back(rec.sc[i] + (rec.sc[i + 1] - rec.sc[i]) * k / 10.0);
    fine.push_back(rec.sc.back());
    const Decomposition at_100 = cvx(rec.sc, 100.0, CvxOptions{});
    const Decomposition at_1000 =
        cvx(fine, 1000.0, CvxOptions{});  // throws if it does not converge
    // A spike train is compared smoothed (the 0.2 s Gaussian, as against the truth above).
    const std::vector<double> a = at_10hz(gaussian_filter(at_100.driver, 100.0, 0.2), 100.0),
                              b = at_10hz(gaussian_filter(at_1000.driver, 1000.0, 0.2), 1000.0);
    const std::size_t n = std::min(a.size(), b.size());
    INFO(name);
    CHECK(correlation(head(a, n), head(b, n)) >= 0.99);
  }
}

TEST_CASE("cvx converges where rounding makes its Newton matrix indefinite", "[eda][cvx]") {
  // The real recordings joined end to end (a step in the conductance at the join): near
  // the optimum a pivot of the Newton matrix comes out non-positive, short of every
  // stopping test (the QP stopped there at iterations 23 and 25 before the matrix's
  // diagonal was raised by the least amount that lets it factor).
  const RealRecording a = real_recording("A"), b = real_recording("B");
  for (const auto& [first, second] : {std::pair{&b, &a}, std::pair{&b, &b}}) {
    std::vector<double> joined = first->sc;
    joined.insert(joined.end(), second->sc.begin(), second->sc.end());
    const Decomposition d = cvx(joined, 100.0, CvxOptions{});  // throws if not converged
    CHECK(d.solver_iterations <= 30);
    CHECK(std::isfinite(d.qp_objective));
  }
}

TEST_CASE("Event windows follow Ledalab's rules: its counts and amplitude sums on A",
          "[eda][events][ledalab]") {
  // tests/data/eda/ledalab_A_era.csv: Ledalab's ERA for the four stimuli of recording A,
  // from its own SCR list. At Ledalab's tau: the counts (Ledalab's peaks closer than two
  // 25 Hz samples counted as one: no driver at the analysis rate separates them) and the
  // amplitude sums within 10%, latencies within one analysis sample.
  const RealRecording rec = real_recording("A");
  CdaOptions o;
  o.fit_tau = false;
  o.tau1_s = rec.reference["ledalab"]["tau1_s"].get<double>();
  o.tau2_s = rec.reference["ledalab"]["tau2_s"].get<double>();
  const Decomposition d = cda(rec.sc, 100.0, o);
  Recording r;
  r.sc_uS = rec.sc;
  r.rate_hz = 100.0;
  for (std::size_t i = 0; i < rec.sc.size(); ++i) r.t_s.push_back(static_cast<double>(i) / 100.0);
  const io::CsvTable era = io::CsvTable::read(kData + "ledalab_A_era.csv");
  const std::vector<double> onsets = era.numbers("onset_s"),
                            counts = era.numbers("scr_count_resolved"),
                            sums = era.numbers("amplitude_sum_uS");
  std::vector<Event> events;
  for (double t : onsets) events.push_back({t, ""});
  const std::vector<EventMeasures> m = event_measures(r, d, events, EventWindow{});
  for (std::size_t i = 0; i < m.size(); ++i) {
    INFO("stimulus at " << onsets[i] << " s: " << m[i].scr_count << " SCRs, "
                        << m[i].amplitude_sum_uS << " uS");
    CHECK(std::abs(m[i].scr_count - counts[i]) <= 0.1 * counts[i]);
    CHECK(m[i].amplitude_sum_uS == Approx(sums[i]).epsilon(0.1).margin(1e-9));
  }
  // The fourth stimulus's main response (its driver peaking 1.7 s after it): Ledalab's 1
  // SCR of 1.60 uS.
  CHECK(m[3].scr_count == 1);
  CHECK(m[3].latency_s == Approx(1.73).margin(0.04));
  // cvx's SCRs are bursts of its spikes: on A as many as cda's within a factor 1.5.
  const Decomposition spikes = cvx(rec.sc, 100.0, CvxOptions{});
  const Decomposition fitted = cda(rec.sc, 100.0, CdaOptions{});
  INFO("cvx " << spikes.scrs.size() << " SCRs, cda " << fitted.scrs.size());
  CHECK(static_cast<double>(spikes.scrs.size()) <= 1.5 * static_cast<double>(fitted.scrs.size()));
  CHECK(static_cast<double>(fitted.scrs.size()) <= 1.5 * static_cast<double>(spikes.scrs.size()));
}

TEST_CASE("A gap longer than --max-gap splits a recording; each segment is decomposed alone",
          "[eda][input]") {
  // 200 s at 10 Hz, the samples from 100 s to 110 s missing.
  std::string csv = "t_s,sc_uS\n";
  std::vector<double> t, sc;
  for (int k = 0; k < 2000; ++k) {
    if (k >= 1000 && k < 1100) continue;
    t.push_back(k / 10.0);
    sc.push_back(5.0 + 0.5 * std::sin(k / 37.0) + 0.001 * k);
    csv += io::format_fixed(t.back(), 2) + "," + io::format_fixed(sc.back(), 6) + "\n";
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "saferoute-test-gap.csv").string();
  io::write_text(path, csv);
  ReadOptions reading;
  reading.resample_hz = 10.0;
  reading.max_gap_s = 1.0;
  const Recording r = read_recording(path, reading);
  REQUIRE(r.segment_starts == std::vector<std::size_t>{0, 1000});
  const std::vector<Recording> parts = segments(r);
  REQUIRE(parts.size() == 2);
  CHECK(parts[1].t_s.front() == Approx(110.0));
  CHECK(parts[1].t_s.size() == 900);

  ProcessOptions o;
  o.method = Method::highpass;
  o.reading = reading;
  const std::string events =
      (std::filesystem::temp_directory_path() / "saferoute-test-gap-events.csv").string();
  io::write_text(events, "onset_s,label\n150,late\n102,in the gap\n20,early\n");
  const Processed p = process_recording(path, events, o);
  std::vector<double> joined;
  for (const Recording& part : parts) {
    const Decomposition d = highpass(part.sc_uS, part.rate_hz, o.highpass);
    joined.insert(joined.end(), d.driver.begin(), d.driver.end());
  }
  CHECK(p.decomposition.driver == joined);
  REQUIRE(p.segments.size() == 2);
  CHECK(p.segments[0].samples == 1000);
  REQUIRE(p.measures.size() == 2);  // the event in the gap is left out, the order kept
  CHECK(p.measures[0].event.label == "late");
  CHECK(p.measures[1].event.label == "early");
  std::filesystem::remove(path);
  std::filesystem::remove(events);
}

TEST_CASE("the shared settings reach every method: given taus, else each method's defaults",
          "[eda][process]") {
  ProcessOptions o;
  o.method = Method::cvx;
  SharedSettings shared;
  shared.scr.min_amplitude_uS = 0.05;
  shared.scr.merge_gap_s = 2.0;
  apply_shared(o, shared);
  CHECK(o.cvx.tau1_s == CvxOptions{}.tau1_s);  // cvx keeps its own defaults, not cda's
  CHECK(o.cvx.tau2_s == CvxOptions{}.tau2_s);
  CHECK(o.highpass.tau1_s == o.cda.tau1_s);
  CHECK(o.cda.scr.merge_gap_s == 2.0);
  CHECK(o.cvx.scr.min_amplitude_uS == 0.05);
  CHECK(o.highpass.scr.min_amplitude_uS == 0.05);
  CHECK(o.window.scr_min_uS == 0.05);

  shared.tau1_s = 0.5;
  shared.tau2_s = 4.0;
  apply_shared(o, shared);
  CHECK(o.cvx.tau1_s == 0.5);
  CHECK(o.cda.tau2_s == 4.0);
  CHECK(o.highpass.tau2_s == 4.0);

  shared.tau2_s = 0.4;  // below tau1: for cvx too, whose own default tau2 is 2
  CHECK(testing::error_message([&] { apply_shared(o, shared); }, io::ExitCode::usage) ==
        "--tau1 must be below --tau2");
}

TEST_CASE("convolve_clamped is the clamped convolution's sum, term by term in its order",
          "[eda][filters]") {
  Rng rng(11);
  std::vector<double> x(500);
  for (double& v : x) v = rng.normal();
  for (std::size_t width : {1, 3, 17, 161, 257}) {
    std::vector<double> w(width);
    for (double& v : w) v = rng.uniform();
    const std::vector<double> out = convolve_clamped(x, w);
    const auto n = static_cast<std::ptrdiff_t>(x.size()),
               h = static_cast<std::ptrdiff_t>(width / 2);
    for (std::ptrdiff_t j = 0; j < n; ++j) {
      double s = 0.0;  // the definition, summed over k = 0, 1, ... as Ledalab's conv does
      for (std::ptrdiff_t k = 0; k <= 2 * h; ++k)
        s += w[static_cast<std::size_t>(k)] *
             x[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(j + h - k, 0, n - 1))];
      REQUIRE(out[static_cast<std::size_t>(j)] == s);  // bit for bit
    }
  }
}

TEST_CASE("CDA's tau fit does not depend on its threads", "[eda][cda]") {
  const std::vector<double> sc =
      io::CsvTable::read(kData + "A_eventrelated_100hz.csv").numbers("sc_uS");
  CdaOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Decomposition a = cda(sc, 100.0, one), b = cda(sc, 100.0, two);
  CHECK(a.tau1_s == b.tau1_s);
  CHECK(a.tau2_s == b.tau2_s);
  CHECK(a.evaluations == b.evaluations);
  CHECK(a.driver == b.driver);
}

TEST_CASE("fixed-lag CDA: a sample is final lag seconds after it, and near the offline driver",
          "[eda][cda][live]") {
  const sim::ParticipantRecording p = simulated_participant(32.0);
  CdaOptions o;
  o.fit_tau = false;
  o.tau1_s = 0.75;  // the simulator's
  o.tau2_s = 2.0;
  const Decomposition offline = cda(p.sc_uS, 32.0, o);
  FixedLagOptions lag;  // 10 s
  const std::vector<double> live = fixed_lag_driver(p.sc_uS, 32.0, o, lag);
  REQUIRE(live.size() == offline.driver.size());
  CHECK(correlation(live, offline.driver) > 0.98);  // measured 0.986
  // Causal up to the lag: cutting the recording at 300 s changes nothing that was final
  // by then (the samples up to 300 s - lag - one step).
  const std::vector<double> cut(p.sc_uS.begin(), p.sc_uS.begin() + 300 * 32);
  const std::vector<double> early = fixed_lag_driver(cut, 32.0, o, lag);
  const std::size_t final_by_then = (300 - 10 - 1) * 32;
  for (std::size_t i = 0; i < final_by_then; ++i) REQUIRE(early[i] == live[i]);
  // A shorter lag is further from the offline driver.
  lag.lag_s = 2.0;
  CHECK(correlation(fixed_lag_driver(p.sc_uS, 32.0, o, lag), offline.driver) <
        correlation(live, offline.driver));
}

TEST_CASE("fixed-lag CDA, sample by sample: each sample once, in order, lag + step after it",
          "[eda][cda][live]") {
  const sim::ParticipantRecording p = simulated_participant(32.0);
  CdaOptions o;
  o.tau1_s = 0.75;
  o.tau2_s = 2.0;
  const FixedLagOptions lag;  // 10 s, steps of 1 s
  FixedLagDecomposer decomposer(32.0, o, lag);
  std::vector<double> driver;
  std::size_t latest_delay = 0;  // samples received after a sample before it was final
  for (std::size_t i = 0; i < p.sc_uS.size(); ++i) {
    for (const FinalSample& f : decomposer.push(p.sc_uS[i])) {
      REQUIRE(f.index == driver.size());
      driver.push_back(f.driver);
      if (f.index >= 60 * 32) latest_delay = std::max(latest_delay, i - f.index);
    }
  }
  // After CDA's first 60 s, a sample is final by lag + step after it (10 s + 1 s).
  CHECK(latest_delay <= (10 + 1) * 32);
  CHECK(latest_delay >= 10 * 32);
  for (const FinalSample& f : decomposer.finish()) {
    REQUIRE(f.index == driver.size());
    driver.push_back(f.driver);
  }
  CHECK(driver == fixed_lag_driver(p.sc_uS, 32.0, o, lag));
}

TEST_CASE("conductance units as files spell them, resistance converted sample by sample",
          "[eda][units]") {
  using Kind = ConductanceUnit::Kind;
  const std::vector<std::pair<std::string, std::string>> spellings = {{"uS", "uS"},
                                                                      {"\xC2\xB5S", "uS"},
                                                                      {"\xCE\xBCS", "uS"},
                                                                      {" microsiemens ", "uS"},
                                                                      {"MicroSiemens", "uS"},
                                                                      {"umho", "uS"},
                                                                      {"nS", "nS"},
                                                                      {"nanosiemens", "nS"},
                                                                      {"mS", "mS"},
                                                                      {"S", "S"},
                                                                      {"siemens", "S"},
                                                                      {"Ohm", "Ohm"},
                                                                      {"\xE2\x84\xA6", "Ohm"},
                                                                      {"ohms", "Ohm"},
                                                                      {"kOhm", "kOhm"},
                                                                      {"k\xCE\xA9", "kOhm"},
                                                                      {"kiloohm", "kOhm"},
                                                                      {"MOhm", "MOhm"},
                                                                      {"M\xE2\x84\xA6", "MOhm"}};
  for (const auto& [text, name] : spellings) {
    INFO(text);
    const auto unit = parse_conductance_unit(text);
    REQUIRE(unit);
    CHECK(unit->name == name);
  }
  // SI prefixes keep their case: "ms" and "MS" are no conductance units; volts are none.
  for (const char* text : {"ms", "MS", "uV", "microvolts", "mV", "", "deg C", "Siemens per m"})
    CHECK_FALSE(parse_conductance_unit(text));
  for (const char* text : {"", "  ", "-", "n/a", "None", "unknown"}) CHECK(states_no_unit(text));
  CHECK_FALSE(states_no_unit("uS"));

  const ConductanceUnit nS = *parse_conductance_unit("nS");
  CHECK(nS.kind == Kind::conductance);
  CHECK(nS.to_uS(13196.868) == Approx(13.196868).epsilon(1e-15));
  // 75 kOhm is 13.33 uS; 0 and negative resistances are no conductance.
  const ConductanceUnit k = *parse_conductance_unit("kOhm");
  CHECK(k.kind == Kind::resistance);
  CHECK(k.to_uS(75.0) == Approx(1e3 / 75.0).epsilon(1e-15));
  CHECK(parse_conductance_unit("MOhm")->to_uS(0.075) == Approx(1e3 / 75.0).epsilon(1e-15));
  CHECK(std::isnan(k.to_uS(0.0)));
  CHECK(std::isnan(k.to_uS(-3.0)));
}

TEST_CASE("plausibility: close time constants, a negative tonic and SCR rates out of range",
          "[eda][plausibility]") {
  Recording r;
  for (int i = 0; i <= 6000; ++i) r.t_s.push_back(i * 0.1);  // 10 minutes
  Decomposition d;
  d.tau1_s = 0.7;
  d.tau2_s = 3.0;
  d.tonic_uS.assign(r.t_s.size(), 5.0);
  for (int k = 0; k < 50; ++k) d.scrs.push_back({k * 12.0, k * 12.0 + 2.0, 0.2});  // 5 a minute
  CHECK(plausibility_warnings(r, d, true).empty());
  CHECK(scrs_per_minute(r, d) == Approx(5.0));

  Decomposition close = d;
  close.tau2_s = 0.8;  // within 20% of tau1
  auto w = plausibility_warnings(r, close, true);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("within 20%") && Catch::Contains("fixed-tau"));
  CHECK_THAT(plausibility_warnings(r, close, false)[0], Catch::Contains("tau2"));

  Decomposition negative = d;
  negative.tonic_uS[3000] = -0.26;
  w = plausibility_warnings(r, negative, true);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("-0.26 uS at t = 300 s"));

  // 40 a minute of 0.2 uS: artefacts; the same count of 0.02 uS is not counted at all.
  Decomposition busy = d, small = d;
  busy.scrs.clear();
  small.scrs.clear();
  for (int k = 0; k < 400; ++k) {
    busy.scrs.push_back({k * 1.5, k * 1.5 + 0.5, 0.2});
    small.scrs.push_back({k * 1.5, k * 1.5 + 0.5, 0.02});
  }
  w = plausibility_warnings(r, busy, true);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("40 SCRs") && Catch::Contains("motion artefacts"));
  w = plausibility_warnings(r, small, true);
  REQUIRE(w.size() == 1);
  CHECK_THAT(w[0], Catch::Contains("0 SCRs") && Catch::Contains("flat or clipped"));
}

TEST_CASE("text exports: names that say skin conductance, units rows, numbered columns",
          "[eda][text]") {
  for (const char* name : {"SC", "EDA", "eda_uS", "GSR (kOhm)", "Skin Conductance",
                           "skin_conductance", "SC/GSR", "Conductance [uS]"})
    CHECK(says_skin_conductance(name));
  for (const char* name : {"t_s", "Time", "ECG", "scl_baseline", "Resp"})
    CHECK_FALSE(says_skin_conductance(name));

  TextLayout layout;
  // A units row is made a comment (the lines keep their numbers), the trailing tab goes,
  // the time column is renamed t_s.
  PreparedText p =
      prepare_text_export("Time\tGSR\t\n[s]\t[kOhm]\t\n0\t75\t\n0.5\t74\t\n", layout, "x.txt");
  CHECK(p.text == "t_s\tGSR\n#[s]\t[kOhm]\t\n0\t75\n0.5\t74\n");
  CHECK(p.column == "GSR");
  CHECK(p.unit == "kOhm");
  CHECK(p.unit_source == "the units row");
  CHECK(p.first_line == 1);
  // No header: numbered columns under a header of its own, line 1 still the file's first.
  p = prepare_text_export("0,1.5\n0.0625,1.52\n", layout, "y.csv");
  CHECK(p.text == "t_s,2\n0,1.5\n0.0625,1.52\n");
  CHECK(p.first_line == 0);
  CHECK(p.column == "2");
  // A unit in a column's name; a column by number; not found: Error(data) with the columns.
  layout.column = "3";
  layout.column_given = true;
  p = prepare_text_export("t_s,ECG,EDA (nS)\n0,1,2\n", layout, "z.csv");
  CHECK(p.column == "EDA (nS)");
  CHECK(p.unit == "nS");
  layout.column = "Temp";
  CHECK_THROWS_WITH(prepare_text_export("t_s,ECG\n0,1\n", layout, "z.csv"),
                    Catch::Contains("columns: t_s,ECG"));
}

TEST_CASE("artefacts: each rule flags its samples with the margin, repair interpolates",
          "[eda][artefacts]") {
  Recording r;
  r.rate_hz = 10.0;
  for (int i = 0; i < 600; ++i) {  // 60 s, a slow wave around 5 uS
    r.t_s.push_back(i * 0.1);
    r.sc_uS.push_back(5.0 + 0.5 * std::sin(i * 0.01));
  }
  CHECK(find_artefacts(r).empty());
  Recording dirty = r;
  dirty.sc_uS[100] = 0.0;   // 10 s: below 0.05 uS (and a jump faster than 10 uS/s)
  dirty.sc_uS[400] = 70.0;  // 40 s: above 60 uS
  const std::vector<Artefact> a = find_artefacts(dirty);
  REQUIRE(a.size() == 2);
  CHECK(a[0].start_s == Approx(4.9));  // 5 s before, less the slope's half span
  CHECK(a[0].end_s == Approx(15.1));
  CHECK(a[0].reason == "below 0.05 uS; faster than 10 uS/s");
  CHECK(a[1].reason == "above 60 uS; faster than 10 uS/s");
  // Margins that meet merge: two spikes 8 s apart are one interval.
  Recording two = r;
  two.sc_uS[100] = two.sc_uS[180] = 0.0;
  CHECK(find_artefacts(two).size() == 1);
  // Repair: the straight line between the valid samples either side.
  repair_artefacts(dirty, a);
  const double left = r.sc_uS[48], right = r.sc_uS[152];
  CHECK(dirty.sc_uS[100] == Approx(left + (right - left) * 52.0 / 104.0));
  CHECK(dirty.sc_uS[300] == r.sc_uS[300]);  // untouched between them
  // SCRs whose peak or onset lies in an artefact are dropped.
  Decomposition d;
  d.scrs = {{3.0, 4.0, 0.2}, {9.0, 11.0, 0.2}, {20.0, 21.0, 0.2}};
  CHECK(drop_scrs_in_artefacts(d, r, a) == 1);
  CHECK(d.scrs.size() == 2);
  // Nothing valid left: Error(data).
  Recording dead = r;
  std::fill(dead.sc_uS.begin(), dead.sc_uS.end(), 0.0);
  CHECK_THROWS_WITH(repair_artefacts(dead, find_artefacts(dead)),
                    Catch::Contains("nothing is left to decompose"));
}
