#include "eda/events.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "eda/ledalab.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/file.hpp"
#include "io/log.hpp"

namespace saferoute::eda {

namespace {
std::string first_column(const io::CsvTable& table, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (table.has_column(n)) return n;
  return "";
}

// An events file as a table: E4's tags.csv (a Unix time per line, no header) under a
// header of its own, keeping the file's line numbers.
io::CsvTable events_table(const std::string& path) {
  std::string text = io::read_text(path);
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  const std::size_t end = text.find_first_of("\r\n", start);
  if (start != std::string::npos && text[start] != '#') {
    const std::string first = text.substr(start, end == std::string::npos ? end : end - start);
    double v = 0.0;
    const auto [stop, ec] = std::from_chars(first.data(), first.data() + first.size(), v);
    if (ec == std::errc() && stop == first.data() + first.size())
      return io::CsvTable::parse("onset_s\n" + text, io::display_name(path), {false, 0});
  }
  return io::CsvTable::parse(std::move(text), io::display_name(path));
}
}  // namespace

EventFile read_events(const std::string& path) {
  const io::CsvTable table = events_table(path);
  const std::string onset = first_column(table, {"onset", "onset_s", "start_s"});
  if (onset.empty())
    io::fail_data("no onset (BIDS), onset_s or start_s column", table.header_location());
  const std::string label = first_column(table, {"trial_type", "label", "flight", "trial"});
  const std::vector<double> onsets = table.numbers(onset, io::range::time);
  const std::vector<std::string> labels =
      label.empty() ? std::vector<std::string>(onsets.size()) : table.strings(label);
  EventFile file;
  std::vector<std::size_t> others;
  for (std::size_t c = 0; c < table.columns(); ++c) {
    if (table.header()[c] == onset || table.header()[c] == label) continue;
    others.push_back(c);
    file.other_columns.push_back(table.header()[c]);
  }
  for (std::size_t i = 0; i < onsets.size(); ++i) {
    Event e{onsets[i], labels[i], {}};
    for (std::size_t c : others) e.other.emplace_back(table.cell(i, c));
    file.events.push_back(std::move(e));
  }
  return file;
}

std::vector<EventMeasures> event_measures(const Recording& r, const Decomposition& d,
                                          const std::vector<Event>& events, const EventWindow& w) {
  if (!(w.from_s < w.to_s)) io::fail_usage("the event window must end after it starts");
  const double t0 = r.t_s.front(), dt = 1.0 / r.rate_hz;
  const std::vector<TroughToPeak> ttp = ledalab_trough_to_peak(r.sc_uS, r.rate_hz);
  std::vector<EventMeasures> out;
  for (const Event& e : events) {
    const double from = e.onset_s + w.from_s, to = e.onset_s + w.to_s;
    if (to <= t0 || from >= r.t_s.back()) {
      io::warn("the window of the event at " + io::format_general(e.onset_s, 6) + " s" +
               (e.label.empty() ? "" : " (" + e.label + ")") +
               " lies outside the recording: left out");
      continue;
    }
    EventMeasures m{e};
    m.latency_s = std::numeric_limits<double>::quiet_NaN();
    for (const Scr& s : d.scrs) {
      const double peak = t0 + s.peak_s;
      if (peak < from || peak > to || s.amplitude_uS < w.scr_min_uS) continue;
      if (m.scr_count++ == 0) m.latency_s = peak - e.onset_s;
      m.amplitude_sum_uS += s.amplitude_uS;
    }
    m.ttp_latency_s = std::numeric_limits<double>::quiet_NaN();
    for (const TroughToPeak& s : ttp) {
      const double onset = t0 + s.onset_s;
      if (onset < from || onset > to || s.amplitude_uS < w.scr_min_uS) continue;
      if (m.ttp_count++ == 0) m.ttp_latency_s = onset - e.onset_s;
      m.ttp_amplitude_sum_uS += s.amplitude_uS;
    }
    const auto lo = static_cast<std::size_t>(std::max(0.0, std::ceil((from - t0) / dt)));
    // A window shorter than a sample period still holds the first sample after its start.
    const auto hi = std::max(
        lo, std::min(r.t_s.size() - 1, static_cast<std::size_t>(std::max(0.0, (to - t0) / dt))));
    double highest_after = -std::numeric_limits<double>::infinity();
    for (std::size_t i = hi + 1; i-- > lo;) {  // backwards: the highest SC after each sample
      m.integrated_driver_uS += d.driver[i] * dt;
      m.max_driver_uS_s = std::max(m.max_driver_uS_s, d.driver[i]);
      m.mean_tonic_uS += d.tonic_uS[i];
      m.global_mean_uS += r.sc_uS[i];
      m.global_max_deflection_uS = std::max(m.global_max_deflection_uS, highest_after - r.sc_uS[i]);
      highest_after = std::max(highest_after, r.sc_uS[i]);
    }
    // As Ledalab: no negative area, no negative maximum.
    m.integrated_driver_uS = std::max(0.0, m.integrated_driver_uS);
    const double count = static_cast<double>(hi - lo + 1);
    m.mean_driver_uS_s = m.integrated_driver_uS / (w.to_s - w.from_s);
    m.mean_tonic_uS /= count;
    m.global_mean_uS /= count;
    out.push_back(m);
  }
  if (!events.empty() && out.empty()) {
    const auto [first, last] =
        std::minmax_element(events.begin(), events.end(),
                            [](const Event& a, const Event& b) { return a.onset_s < b.onset_s; });
    io::fail_data("every one of the " + std::to_string(events.size()) +
                      " events lies outside the recording: its time runs from " +
                      io::format_general(r.t_s.front(), 10) + " to " +
                      io::format_general(r.t_s.back(), 10) + " s, the events' from " +
                      io::format_general(first->onset_s, 10) + " to " +
                      io::format_general(last->onset_s, 10) +
                      " s (events relative to the start of a recording on a clock of its own, "
                      "as an E4's Unix time?)",
                  {r.origin.file});
  }
  return out;
}

std::vector<Event> marker_events(const Recording& r) {
  std::vector<Event> out;
  for (const Marker& m : r.markers) out.push_back({m.t_s, m.label, {}});
  return out;
}

std::string event_measures_csv(const std::vector<EventMeasures>& measures,
                               const std::vector<std::string>& other_columns) {
  std::vector<io::CsvColumn> columns{{"onset_s", 6},          {"label", 0},
                                     {"scr_count", 0},        {"latency_s", 3},
                                     {"amplitude_sum_uS", 6}, {"iscr_uS", 6},
                                     {"mean_driver_uS_s", 6}, {"max_driver_uS_s", 6},
                                     {"mean_tonic_uS", 6},    {"ttp_scr_count", 0},
                                     {"ttp_latency_s", 3},    {"ttp_amplitude_sum_uS", 6},
                                     {"global_mean_uS", 6},   {"global_max_deflection_uS", 6}};
  // The event file's own columns, after the measures (a name the measures use is prefixed).
  for (const std::string& c : other_columns) {
    const bool taken = std::any_of(columns.begin(), columns.end(),
                                   [&](const io::CsvColumn& k) { return k.name == c; });
    columns.push_back({taken ? "event_" + c : c, 0});
  }
  io::CsvWriter w(columns);
  for (const EventMeasures& m : measures) {
    w.add(m.event.onset_s).add(m.event.label).add(m.scr_count);
    if (m.scr_count > 0) {
      w.add(m.latency_s);
    } else {
      w.add_empty();
    }
    w.add(m.amplitude_sum_uS)
        .add(m.integrated_driver_uS)
        .add(m.mean_driver_uS_s)
        .add(m.max_driver_uS_s)
        .add(m.mean_tonic_uS)
        .add(m.ttp_count);
    if (m.ttp_count > 0) {
      w.add(m.ttp_latency_s);
    } else {
      w.add_empty();
    }
    w.add(m.ttp_amplitude_sum_uS).add(m.global_mean_uS).add(m.global_max_deflection_uS);
    for (const std::string& v : m.event.other) w.add(v);
    w.end_row();
  }
  return std::move(w).text();
}

}  // namespace saferoute::eda
