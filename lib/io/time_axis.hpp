// A column of time stamps read from a CSV table, each with its line for messages: the one
// time-axis reader of every tool (experiment files, skin-conductance recordings).
#pragma once

#include <string>
#include <vector>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace saferoute::io {

struct TimeAxis {
  std::string source;
  std::vector<double> t_s;
  std::vector<std::size_t> line;
  Location location(std::size_t i) const { return {source, line.at(i), 1}; }
};

// Time stamps from column `name` of `table`; Error(data) unless strictly increasing.
TimeAxis read_time_axis(const CsvTable& table, const std::string& name = "t_s");

}  // namespace saferoute::io
