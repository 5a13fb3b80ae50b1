#include "eda/recording.hpp"

#include <algorithm>
#include <cmath>

#include "experiment/recordings.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/version.hpp"

namespace saferoute::eda {
namespace {

constexpr double kFlatLine_uS = 1e-9;  // a range below this is no signal

// Every sample within io::range::skin_conductance (the message says what a value above it
// usually is), and a warning for the samples where an electrode is probably off.
void check_conductance(const io::CsvTable& table, const std::string& column,
                       const std::vector<double>& sc_uS) {
  const std::size_t col = table.column_index(column);
  const io::Range& range = io::range::skin_conductance;
  std::size_t off = 0, first_off = 0;
  for (std::size_t i = 0; i < sc_uS.size(); ++i) {
    if (sc_uS[i] > range.highest && sc_uS[i] <= 1e8) {  // the size of nS and ADC counts
      io::fail_data(
          "'" + column + "' = " + table.cell(i, col) + " is outside the " + range.describe() +
              " (values in nS or mS? say so with --sc-unit; raw ADC counts? the tools expect uS)",
          table.location(i, col));
    }
    io::check_range(range, sc_uS[i], column, table.location(i, col));
    if (sc_uS[i] < io::range::kSkinConductanceOff_uS && off++ == 0) first_off = i;
  }
  if (off > 0) {
    io::warn(io::format_location(table.location(first_off, col)) + std::to_string(off) +
             " samples below " + io::format_general(io::range::kSkinConductanceOff_uS, 3) +
             " uS (an electrode off?); they are decomposed as they are");
  }
}

}  // namespace

double rate_of(const std::vector<double>& t_s) {
  const double rate =
      static_cast<double>(t_s.size() - 1) / (t_s.back() - t_s.front());  // the whole span's
  // Time stamps written with a few decimals (k / 100 as 0.01, 0.02, ...) give a rate a few
  // 1e-14 off: the round value it stands for, so that t_s and --rate give the same result.
  const double round = std::round(rate * 1000.0) / 1000.0;
  return std::abs(rate - round) <= 1e-9 * round ? round : rate;
}

Recording read_recording(const std::string& path, const ReadOptions& o) {
  const io::CsvTable table = io::CsvTable::read(path);
  const std::string& column = o.column;
  if (!table.has_column(column)) {
    io::fail_data("no column '" + column + "' (choose one with --column)", table.header_location());
  }
  if (o.rate_hz > 0.0 && table.has_column("t_s") && !o.ignore_time) {
    io::fail_usage(io::display_name(path) +
                   " has a t_s column, which gives the rate: --rate is for files without one "
                   "(add --ignore-time to replace its time stamps by i / rate)");
  }
  if (o.ignore_time && !(o.rate_hz > 0.0)) io::fail_usage("--ignore-time needs --rate");
  Recording r;
  r.sc_uS = table.numbers(column);
  for (double& v : r.sc_uS) v *= o.uS_per_sc_unit;
  if (r.sc_uS.size() < 3) io::fail_data("fewer than 3 samples", table.header_location());
  check_conductance(table, column, r.sc_uS);
  const auto [lowest, highest] = std::minmax_element(r.sc_uS.begin(), r.sc_uS.end());
  if (*highest - *lowest < kFlatLine_uS) {
    io::fail_data("the conductance is a flat line (range " +
                      io::format_general(*highest - *lowest, 3) + " uS): nothing to decompose",
                  table.header_location());
  }
  if (o.rate_hz > 0.0) {
    r.rate_hz = io::check_range(io::range::eda_rate, o.rate_hz, "sampling rate");
    for (std::size_t i = 0; i < r.sc_uS.size(); ++i)
      r.t_s.push_back(static_cast<double>(i) / o.rate_hz);
    return r;
  }
  if (!table.has_column("t_s")) {
    io::fail_data("no t_s column: give the sampling rate with --rate", table.header_location());
  }
  // Sorted and without repeats, as every experiment file; then uniform, as CDA needs.
  r.t_s = experiment::read_time_axis(table).t_s;
  for (double& t : r.t_s) t *= o.seconds_per_time_unit;
  std::vector<double> steps;
  for (std::size_t i = 1; i < r.t_s.size(); ++i) steps.push_back(r.t_s[i] - r.t_s[i - 1]);
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double step = sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (std::abs(steps[i] - step) > 0.01 * step) {
      io::fail_data("t_s is not uniform: step " + io::format_general(steps[i], 6) +
                        " s, expected " + io::format_general(step, 6) +
                        " s (a gap or a jitter over 1%)",
                    table.location(i + 1, table.column_index("t_s")));
    }
  }
  const double implied = rate_of(r.t_s);
  if (!(implied >= kPlausibleRateLow_Hz && implied <= kPlausibleRateHigh_Hz)) {
    io::fail_data("t_s implies a sampling rate of " + io::format_general(implied, 4) +
                      " Hz, outside the 1 Hz to 10 kHz of skin conductance: are the time stamps "
                      "in ms or us? (say so with --time-unit ms or us)",
                  table.location(1, table.column_index("t_s")));
  }
  r.rate_hz = implied;
  return r;
}

std::string decomposition_csv(const Recording& r, const Decomposition& d) {
  io::CsvWriter w({{"t_s", 6}, {"sc_uS", 6}, {"tonic_uS", 6}, {"phasic_uS", 6}, {"driver", 6}});
  for (std::size_t i = 0; i < r.sc_uS.size(); ++i) {
    w.add(r.t_s[i]).add(r.sc_uS[i]).add(d.tonic_uS[i]).add(d.phasic_uS[i]).add(d.driver[i]);
    w.end_row();
  }
  return w.text();
}

io::Json report_json(const std::string& method, const Recording& r, const Decomposition& d,
                     const io::Json& options) {
  io::Json scrs = io::Json::array();
  for (const Scr& s : d.scrs) {
    scrs.push_back({{"onset_s", r.t_s.front() + s.onset_s},
                    {"peak_s", r.t_s.front() + s.peak_s},
                    {"amplitude_uS", s.amplitude_uS}});
  }
  io::Json out = {{"format", "saferoute-eda-report"},
                  {"format_version", 1},
                  {"generator", std::string("eda-preprocess ") + kVersion},
                  {"method", method},
                  {"rate_hz", r.rate_hz},
                  {"samples", r.sc_uS.size()},
                  {"tau1_s", d.tau1_s},
                  {"tau2_s", d.tau2_s},
                  {"scrs", scrs},
                  {"options", options}};
  if (method == "cda") {
    out["criteria"] = {{"indistinctness", d.criteria.indistinctness},
                       {"negativity", d.criteria.negativity},
                       {"compound", d.criteria.compound()}};
    if (d.ledalab) {
      out["ledalab_criterion"] = {{"discreteness", d.ledalab->discreteness},
                                  {"negativity", d.ledalab->negativity},
                                  {"compound", d.ledalab->compound()},
                                  {"decimated_compound", d.ledalab->decimated_compound},
                                  {"decimated_rate_hz", d.ledalab->analysis_rate_hz},
                                  {"full_rate", d.ledalab->full_rate}};
    }
    out["evaluations"] = d.evaluations;
  }
  if (method == "cvx")
    out["qp"] = {{"objective", d.qp_objective}, {"iterations", d.solver_iterations}};
  return out;
}

}  // namespace saferoute::eda
