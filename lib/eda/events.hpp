// Ledalab-style event-related measures: for each event, the SCRs and the driver within a
// response window after its onset.
#pragma once

#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "eda/recording.hpp"

namespace saferoute::eda {

struct Event {
  double onset_s;
  std::string label;
  std::vector<std::string> other = {};  // the file's other columns, as written
};

struct EventWindow {
  double from_s = 1.0, to_s = 4.0;  // after the onset
  double scr_min_uS = 0.01;         // smaller SCRs are not counted
};

// Ledalab's event-related measures (its export_era), for any method's decomposition.
struct EventMeasures {
  Event event;
  // SCRs of at least scr_min whose driver peak (Ledalab's SCR onset) is in the window.
  int scr_count = 0;
  double latency_s = 0.0;  // of the first of them after the event onset (NaN: none)
  double amplitude_sum_uS = 0.0;
  double integrated_driver_uS = 0.0;  // ISCR: time integral of the phasic driver, at least 0
  double mean_driver_uS_s = 0.0;      // "SCR": ISCR over the window's length
  double max_driver_uS_s = 0.0;       // "PhasicMax", at least 0
  double mean_tonic_uS = 0.0;
  // Trough-to-peak (TTP): rises of the SC smoothed over 0.5 s whose trough is in the
  // window, of at least scr_min.
  int ttp_count = 0;
  double ttp_latency_s = 0.0;  // NaN: none
  double ttp_amplitude_sum_uS = 0.0;
  // Global: the mean SC over the window, and its largest rise within it.
  double global_mean_uS = 0.0;
  double global_max_deflection_uS = 0.0;
};

// The events of a file in BIDS's convention (onset, duration, trial_type; TSV) or the
// project's (onset_s or start_s, label or flight; an events.csv of a study): the onset,
// a label (trial_type, label, flight or trial, the first there is) and every other column
// kept as text, so that measures can carry them.
struct EventFile {
  std::vector<Event> events;
  std::vector<std::string> other_columns;
};
// E4's tags.csv (one Unix time per line, no header) is read as onsets.
EventFile read_events(const std::string& path);

// The events the recording marks itself (ReadOptions::events_column).
std::vector<Event> marker_events(const Recording& r);

// Windows are clipped to the recording; an event whose window lies outside it is left out
// with a warning naming it, and when every one does, Error(data) with both time spans.
std::vector<EventMeasures> event_measures(const Recording& recording, const Decomposition& d,
                                          const std::vector<Event>& events,
                                          const EventWindow& window);

// onset_s, label, scr_count, latency_s, amplitude_sum_uS, iscr_uS, mean_driver_uS_s,
// max_driver_uS_s, mean_tonic_uS, ttp_count, ttp_latency_s, ttp_amplitude_sum_uS,
// global_mean_uS, global_max_deflection_uS (latencies empty when there is no SCR), then
// the event file's other columns.
std::string event_measures_csv(const std::vector<EventMeasures>& measures,
                               const std::vector<std::string>& other_columns = {});

}  // namespace saferoute::eda
