// A column of time stamps read from a CSV table, each with its line for messages: the one
// time-axis reader of every tool (experiment files, skin-conductance recordings).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/ranges.hpp"

namespace saferoute::io {

struct TimeAxis {
  std::string source;
  std::vector<double> t_s;
  std::vector<std::size_t> line;
  Location location(std::size_t i) const { return {source, line.at(i), 1}; }
};

// Time stamps from column `name` of `table`; Error(data) unless strictly increasing.
TimeAxis read_time_axis(const CsvTable& table, const std::string& name = "t_s");

// How the samples of a signal table are timed: by its t_s column, in units of
// seconds_per_unit s; or, with rate_hz (in `rates`), as i / rate_hz from 0, for a file
// without that column (a Biopac or NeuroKit export). A file that has the column is refused
// a rate unless `replace_time` (offered by the tool as option "ignore-time").
struct SampleClock {
  std::optional<double> rate_hz;
  double seconds_per_unit = 1.0;
  Range rates = range::rate;
  bool offers_replace_time = false;
  bool replace_time = false;
};
// The one reader of a signal's time axis (skin conductance, phasic signals). A usage error
// for a rate the column contradicts, or replace_time without a rate; a data error for a
// table with neither.
TimeAxis read_sample_times(const CsvTable& table, const SampleClock& clock);

}  // namespace saferoute::io
