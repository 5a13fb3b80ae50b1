#include "io/time_axis.hpp"

#include "io/ranges.hpp"

namespace saferoute::io {

TimeAxis read_time_axis(const CsvTable& table, const std::string& name) {
  TimeAxis axis;
  axis.source = table.source();
  axis.t_s = table.numbers(name, range::time);
  const std::size_t col = table.column_index(name);
  axis.line.resize(table.rows());
  for (std::size_t i = 0; i < table.rows(); ++i) {
    axis.line[i] = table.line(i);
    if (i == 0) continue;
    const double prev = axis.t_s[i - 1], t = axis.t_s[i];
    if (t == prev) {
      fail_data("duplicate time stamp " + name + " = " + std::string(table.cell(i, col)) +
                    " (also on line " + std::to_string(axis.line[i - 1]) + ")",
                table.location(i, col));
    }
    if (t < prev) {
      fail_data("time goes backwards: " + name + " = " + std::string(table.cell(i, col)) +
                    " after " + std::string(table.cell(i - 1, col)) +
                    " (rows must be sorted by time)",
                table.location(i, col));
    }
  }
  return axis;
}

}  // namespace saferoute::io
