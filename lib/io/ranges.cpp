#include "io/ranges.hpp"

#include "io/csv.hpp"

namespace saferoute::io {

std::string Range::describe() const {
  return std::string(quantity) + " range " + format_general(lowest, 6) + " to " +
         format_general(highest, 6) + " " + unit;
}

double check_range(const Range& range, double value, const std::string& name,
                   const Location& where) {
  if (!range.contains(value)) {
    fail_data(
        "'" + name + "' = " + format_general(value, 6) + " is outside the " + range.describe(),
        where);
  }
  return value;
}

void check_sample_count(double samples, const std::string& what, const Location& where) {
  if (!(samples <= range::kMaxSamples)) {
    fail_data(what + " would need " + format_general(samples, 3) + " samples, more than the " +
                  format_general(range::kMaxSamples, 3) + " allowed",
              where);
  }
}

}  // namespace saferoute::io
