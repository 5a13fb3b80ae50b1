// eda-preprocess's accuracy and speed tables for `make bench` (scripts/bench): Markdown on
// stdout. Usage: saferoute_eda_bench SOURCE_DIR (reads tests/data/eda for the real
// recordings and their Ledalab and cvxEDA references).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "eda/compare.hpp"
#include "eda/cvx.hpp"
#include "eda/filters.hpp"
#include "eda/highpass.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"
#include "sim/participant.hpp"

using namespace saferoute;
using namespace saferoute::eda;

namespace {

constexpr int kRuns = 5;

struct Timing {
  double median_s, min_s, max_s;
};

Timing time_it(const std::function<void()>& run) {
  std::vector<double> s;
  for (int i = 0; i < kRuns; ++i) {
    const auto began = std::chrono::steady_clock::now();
    run();
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count());
  }
  std::sort(s.begin(), s.end());
  return {s[kRuns / 2], s.front(), s.back()};
}

sim::ParticipantRecording participant(double rate_hz, std::size_t index) {
  sim::SimulationParameters p;
  p.eda.rate_hz = rate_hz;
  return sim::simulate_participant(p, sim::make_flights(p), 2024, index, "P");
}

CdaOptions at_tau(double tau1, double tau2) {
  CdaOptions o;
  o.fit_tau = false;
  o.tau1_s = tau1;
  o.tau2_s = tau2;
  return o;
}

void accuracy_table() {
  std::printf(
      "### Against the simulator's truth (5 participants, 10 min at 32 Hz; true tau 0.75, 2 "
      "s)\n\n");
  std::printf(
      "Driver: correlation with the true driver at 10 Hz (cvx: its spike train smoothed by the\n");
  std::printf(
      "0.2 s Gaussian); tonic: RMS difference from the true tonic. Mean (min to max) over the\n");
  std::printf("participants.\n\n");
  std::printf(
      "| method | driver r | tonic RMS (uS) | tau1 (s) | tau2 (s) | response peak (s, true 1.18) "
      "|\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  const int n = 5;
  const double rate = 32.0;
  std::vector<sim::ParticipantRecording> people;
  for (int i = 0; i < n; ++i) people.push_back(participant(rate, static_cast<std::size_t>(i)));
  const auto row = [&](const char* name,
                       const std::function<Decomposition(const std::vector<double>&)>& method,
                       bool smooth) {
    std::vector<double> r, tonic, t1, t2, peak;
    for (const auto& p : people) {
      const Decomposition d = method(p.sc_uS);
      const std::vector<double> driver =
          smooth ? deconvolve(d.driver, rate, 1e-9, 2e-9, 0.2) : d.driver;
      r.push_back(correlation(at_10hz(driver, rate), at_10hz(p.driver_true, rate)));
      tonic.push_back(rms_difference(d.tonic_uS, p.tonic_true));
      t1.push_back(d.tau1_s);
      t2.push_back(d.tau2_s);
      peak.push_back(std::abs(d.tau2_s - d.tau1_s) < 1e-9
                         ? d.tau1_s
                         : d.tau1_s * d.tau2_s * std::log(d.tau2_s / d.tau1_s) /
                               (d.tau2_s - d.tau1_s));
    }
    const auto cell = [](const std::vector<double>& v, const char* format) {
      const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
      char text[96];
      std::snprintf(text, sizeof text, format, mean, *std::min_element(v.begin(), v.end()),
                    *std::max_element(v.begin(), v.end()));
      return std::string(text);
    };
    std::printf("| %s | %s | %s | %s | %s | %s |\n", name, cell(r, "%.3f (%.3f to %.3f)").c_str(),
                cell(tonic, "%.3f (%.3f to %.3f)").c_str(), cell(t1, "%.2f (%.2f to %.2f)").c_str(),
                cell(t2, "%.2f (%.2f to %.2f)").c_str(), cell(peak, "%.2f (%.2f to %.2f)").c_str());
  };
  row(
      "cda, tau fitted", [&](const auto& sc) { return cda(sc, rate, CdaOptions{}); }, false);
  row(
      "cda, true tau", [&](const auto& sc) { return cda(sc, rate, at_tau(0.75, 2.0)); }, false);
  row(
      "cvx (its tau 0.7, 2)", [&](const auto& sc) { return cvx(sc, rate, CvxOptions{}); }, true);
  row(
      "highpass", [&](const auto& sc) { return highpass(sc, rate, HighpassOptions{}); }, false);
  std::printf("\n");
}

void ledalab_table(const std::string& data) {
  std::printf(
      "### Against Ledalab 3.4.9 and cvxEDA on the real recordings (tests/data/eda, 100 Hz)\n\n");
  std::printf(
      "| recording, tau | tau (s) | Ledalab's criterion | the tool's criterion | driver r at "
      "Ledalab's tau | tonic RMS at Ledalab's tau (uS) | cvx objective | cvxEDA objective | cvx "
      "time (s) | cvxEDA time in its reference run (s) |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  const io::Json reference = io::read_json(data + "reference.json");
  for (const std::string name : {"A", "B"}) {
    const std::string stem = name == "A" ? "A_eventrelated" : "B_resting";
    const std::vector<double> sc = io::CsvTable::read(data + stem + "_100hz.csv").numbers("sc_uS");
    const io::CsvTable ledalab = io::CsvTable::read(data + "ledalab_" + name + "_fixtau_10hz.csv");
    const io::Json& ref = reference[name];
    const double lt1 = ref["ledalab"]["tau1_s"].get<double>(),
                 lt2 = ref["ledalab"]["tau2_s"].get<double>();
    const Decomposition fitted = cda(sc, 100.0, CdaOptions{});
    CdaOptions own;
    own.criterion = FitCriterion::analysis;
    const Decomposition by_own = cda(sc, 100.0, own);
    const Decomposition given = cda(sc, 100.0, at_tau(lt1, lt2));
    std::vector<double> driver = ledalab.numbers("driver"), tonic = ledalab.numbers("tonic_uS");
    driver.resize(driver.size() - 10);  // Ledalab's end artefact
    tonic.resize(tonic.size() - 10);
    const double r = correlation(at_10hz(given.driver, 100.0), driver);
    const double t = rms_difference(at_10hz(given.tonic_uS, 100.0), tonic);
    const double mean = ref["cvxeda"]["zscore_mean_uS"].get<double>(),
                 sd = ref["cvxeda"]["zscore_std_uS"].get<double>();
    std::vector<double> z(sc.size());
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = (sc[i] - mean) / sd;
    CvxSolution s;
    const Timing cvx_time = time_it([&] { s = cvx_solve(z, 100.0, CvxOptions{}); });
    const auto criteria = [](const Decomposition& d) {
      return std::make_pair(d.ledalab->compound(), d.criteria.compound());
    };
    const auto [l0, o0] = criteria(given);
    const auto [l1, o1] = criteria(fitted);
    const auto [l2, o2] = criteria(by_own);
    std::printf("| %s, Ledalab's | %.3f, %.3f | %.4f | %.4f | | | | | | |\n", name.c_str(), lt1,
                lt2, l0, o0);
    std::printf(
        "| %s, fitted by Ledalab's criterion (default) | %.3f, %.3f | %.4f | %.4f | %.4f | "
        "%.3f | %.7f | %.7f | %.3f | %.2f |\n",
        name.c_str(), fitted.tau1_s, fitted.tau2_s, l1, o1, r, t, s.objective,
        ref["cvxeda"]["objective"].get<double>(), cvx_time.median_s,
        ref["cvxeda"]["wall_median_s"].get<double>());
    std::printf(
        "| %s, fitted by the tool's (`--criterion analysis`) | %.3f, %.3f | %.4f | %.4f | | "
        "| | | | |\n",
        name.c_str(), by_own.tau1_s, by_own.tau2_s, l2, o2);
  }
  std::printf(
      "\nLedalab's criterion as Ledalab evaluates it (lib/eda/ledalab.hpp; it gives Ledalab's own "
      "printed\nvalues, 1.2608 on A and 0.2687 on B, for Ledalab's tau); the tool's: the same "
      "formula on this\ntool's decomposition at its 25 Hz analysis rate.\n\n");
}

void speed_table() {
  std::printf("### Speed (library calls, medians of %d runs)\n\n", kRuns);
  std::printf("| decomposition | median s | min | max |\n|---|---:|---:|---:|\n");
  const auto row = [](const char* name, const std::function<void()>& run) {
    const Timing t = time_it(run);
    std::printf("| %s | %.3f | %.3f | %.3f |\n", name, t.median_s, t.min_s, t.max_s);
  };
  const sim::ParticipantRecording p32 = participant(32.0, 0), p1000 = participant(1000.0, 0);
  char name[128];
  std::snprintf(name, sizeof name, "cda with tau fitted, %.0f s at 32 Hz", p32.t_s.back());
  row(name, [&] { (void)cda(p32.sc_uS, 32.0, CdaOptions{}); });
  std::snprintf(name, sizeof name, "cda with tau fitted, %.0f s at 1000 Hz", p1000.t_s.back());
  row(name, [&] { (void)cda(p1000.sc_uS, 1000.0, CdaOptions{}); });
  std::snprintf(name, sizeof name, "cvx, %.0f s at 32 Hz", p32.t_s.back());
  row(name, [&] { (void)cvx(p32.sc_uS, 32.0, CvxOptions{}); });
  std::snprintf(name, sizeof name, "highpass, %.0f s at 32 Hz", p32.t_s.back());
  row(name, [&] { (void)highpass(p32.sc_uS, 32.0, HighpassOptions{}); });
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: saferoute_eda_bench SOURCE_DIR\n");
    return 64;
  }
  const std::string data = std::string(argv[1]) + "/tests/data/eda/";
  speed_table();
  accuracy_table();
  ledalab_table(data);
  return 0;
}
