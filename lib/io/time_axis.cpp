#include "io/time_axis.hpp"

#include "io/log.hpp"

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

TimeAxis read_sample_times(const CsvTable& table, const SampleClock& clock) {
  const bool has_time = table.has_column("t_s");
  if (clock.replace_time && !clock.rate_hz)
    fail_usage(option("ignore-time") + " needs " + option("rate"));
  if (clock.rate_hz && has_time && !clock.replace_time) {
    fail_usage(table.source() + " has a t_s column, which gives the rate: " + option("rate") +
               " is for files without one" +
               (clock.offers_replace_time
                    ? " (add " + option("ignore-time") + " to replace its time stamps by i / rate)"
                    : ""));
  }
  if (!clock.rate_hz) {
    if (!has_time)
      fail_data("no t_s column: give the sampling rate with " + option("rate"),
                table.header_location());
    TimeAxis axis = read_time_axis(table);
    for (double& t : axis.t_s) t *= clock.seconds_per_unit;
    return axis;
  }
  const double rate = check_range(clock.rates, *clock.rate_hz, "sampling rate");
  TimeAxis axis;
  axis.source = table.source();
  axis.t_s.reserve(table.rows());
  axis.line.reserve(table.rows());
  for (std::size_t i = 0; i < table.rows(); ++i) {
    axis.t_s.push_back(static_cast<double>(i) / rate);
    axis.line.push_back(table.line(i));
  }
  return axis;
}

}  // namespace saferoute::io
