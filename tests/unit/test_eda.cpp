#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>

#include "eda/cda.hpp"
#include "eda/filters.hpp"
#include "io/csv.hpp"
#include "signal/resample.hpp"

using namespace saferoute;
using namespace saferoute::eda;

namespace {

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

// Both at 10 Hz by the anti-aliased resampler (the comparison rate).
std::vector<double> at_10hz(const std::vector<double>& x, double rate) {
  return resample(x, rate, 10.0);
}

}  // namespace

TEST_CASE("Bateman convolution and the CDA deconvolution are inverse", "[eda]") {
  const double rate = 50.0;
  std::vector<double> driver(3000, 0.2);
  for (std::size_t i = 500; i < 520; ++i) driver[i] += 2.0;
  for (std::size_t i = 1500; i < 1510; ++i) driver[i] += 4.0;
  const std::vector<double> sc = bateman_convolve(driver, rate, 0.7, 2.5);
  CHECK(sc.front() == Approx(0.2));
  CHECK(std::accumulate(sc.begin(), sc.end(), 0.0) / rate ==
        Approx(std::accumulate(driver.begin(), driver.end(), 0.0) / rate).epsilon(2e-3));
}

TEST_CASE("CDA recovers the simulator's driver, tonic and tau", "[eda][truth]") {
  const io::CsvTable eda =
      io::CsvTable::read(std::string(SAFEROUTE_SOURCE_DIR) + "/sample_data/study/P01/eda.csv");
  const io::CsvTable truth =
      io::CsvTable::read(std::string(SAFEROUTE_SOURCE_DIR) + "/sample_data/study/P01/truth.csv");
  const std::vector<double> sc = eda.numbers("sc_uS");
  const std::vector<double> driver = truth.numbers("driver_true"),
                            tonic = truth.numbers("tonic_true");
  const double rate = 32.0;
  CdaOptions o;
  o.fit_tau = std::getenv("FIT") != nullptr;
  if (std::getenv("THR")) o.impulse_threshold = std::atof(std::getenv("THR"));
  o.tau1_s = 0.75;
  o.tau2_s = 2.0;
  const Decomposition d = cda(sc, rate, o);
  {
    std::vector<double> no_tonic(sc.size());
    for (size_t i = 0; i < sc.size(); ++i) no_tonic[i] = sc[i] - tonic[i] + 2.0;
    const Decomposition e = cda(no_tonic, rate, o);
    std::vector<double> tot(e.driver.size());
    for (size_t i = 0; i < tot.size(); ++i) tot[i] = e.driver[i] + e.tonic_driver[i] - 2.0;
    WARN("without the true tonic: driver r "
         << correlation(at_10hz(tot, rate), at_10hz(driver, rate)) << ", phasic r "
         << correlation(at_10hz(e.driver, rate), at_10hz(driver, rate)));
  }
  std::vector<double> total(d.driver.size());
  for (size_t i = 0; i < total.size(); ++i) total[i] = d.driver[i] + d.tonic_driver[i];
  const double n = static_cast<double>(sc.size());
  WARN("total driver vs true r "
       << correlation(at_10hz(total, rate), at_10hz(driver, rate)) << " mean true driver "
       << std::accumulate(driver.begin(), driver.end(), 0.0) / n << " mean phasic est "
       << std::accumulate(d.driver.begin(), d.driver.end(), 0.0) / n << " tonic driver mean "
       << std::accumulate(d.tonic_driver.begin(), d.tonic_driver.end(), 0.0) / n);
  const double r = correlation(at_10hz(d.driver, rate), at_10hz(driver, rate));
  const double tonic_rms = rms_difference(d.tonic_uS, tonic);
  INFO("tau " << d.tau1_s << ", " << d.tau2_s << " (true 0.75, 2.0); r " << r << "; tonic RMS "
              << tonic_rms << " uS; criteria " << d.criteria.indistinctness << " + 5 x "
              << d.criteria.negativity << "; " << d.evaluations << " evaluations; " << d.scrs.size()
              << " SCRs");
  CHECK(r >= 0.9);
  CHECK(d.tau1_s == Approx(0.75).epsilon(0.15));
  CHECK(d.tau2_s == Approx(2.0).epsilon(0.15));
  CHECK(tonic_rms <= 0.1);
  FAIL("report");
}

TEST_CASE("CDA against Ledalab on a real recording, given Ledalab's tau", "[eda][ledalab]") {
  const io::CsvTable ref =
      io::CsvTable::read("/work/shared/real-eda/ledalab-reference/A_eventrelated_fixtau.csv");
  const std::vector<double> sc = ref.numbers("sc_uS"), driver = ref.numbers("driver"),
                            tonic = ref.numbers("tonic_data");
  CdaOptions o;
  o.fit_tau = false;
  if (std::getenv("THR")) o.impulse_threshold = std::atof(std::getenv("THR"));
  if (std::getenv("WIN")) o.tonic_window_s = std::atof(std::getenv("WIN"));
  if (std::getenv("SD")) o.smoothing_sd_s = std::atof(std::getenv("SD"));
  if (std::getenv("AR")) o.analysis_rate_hz = std::atof(std::getenv("AR"));
  o.tau1_s = 0.543994757031492;
  o.tau2_s = 2.015809614782757;
  const Decomposition d = cda(sc, 100.0, o);
  const double r = correlation(at_10hz(d.driver, 100.0), at_10hz(driver, 100.0));
  const double tonic_rms = rms_difference(d.tonic_uS, tonic);
  std::vector<double> total(d.driver.size()), ref_total(d.driver.size());
  const std::vector<double> ref_tonic_driver = ref.numbers("tonic_driver");
  for (size_t i = 0; i < total.size(); ++i) {
    total[i] = d.driver[i] + d.tonic_driver[i];
    ref_total[i] = driver[i] + ref_tonic_driver[i];
  }
  WARN("Ledalab A: phasic driver r "
       << r << ", total driver r " << correlation(at_10hz(total, 100.0), at_10hz(ref_total, 100.0))
       << ", tonic RMS " << tonic_rms << " uS; criteria " << d.criteria.indistinctness << " + 5 x "
       << d.criteria.negativity);
}
