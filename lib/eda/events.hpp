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
};

struct EventWindow {
  double from_s = 1.0, to_s = 4.0;  // after the onset
  double scr_min_uS = 0.01;         // smaller SCRs are not counted
};

struct EventMeasures {
  Event event;
  int scr_count = 0;       // SCRs of at least scr_min with their onset in the window
  double latency_s = 0.0;  // of the first of them after the event onset (NaN: none)
  double amplitude_sum_uS = 0.0;
  double integrated_driver_uS = 0.0;  // ISCR: time integral of the phasic driver (uS/s x s)
  double mean_driver_uS_s = 0.0;      // "SCR": its mean
  double max_driver_uS_s = 0.0;       // "PhasicMax"
  double mean_tonic_uS = 0.0;
};

// Events from a CSV with a column onset_s (or start_s, as in vr-simulate's events.csv) and
// optionally a label column (label, or flight).
std::vector<Event> read_events(const std::string& path);

// Windows are clipped to the recording; an event whose window lies outside it is an error.
std::vector<EventMeasures> event_measures(const Recording& recording, const Decomposition& d,
                                          const std::vector<Event>& events,
                                          const EventWindow& window);

// onset_s, label, scr_count, latency_s, amplitude_sum_uS, iscr_uS, mean_driver_uS_s,
// max_driver_uS_s, mean_tonic_uS (latency empty when there is no SCR).
std::string event_measures_csv(const std::vector<EventMeasures>& measures);

}  // namespace saferoute::eda
