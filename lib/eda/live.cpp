#include "eda/live.hpp"

#include <cmath>
#include <deque>
#include <memory>
#include <ostream>
#include <utility>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/ranges.hpp"

namespace saferoute::eda {
namespace {

const std::vector<io::CsvColumn> kColumns{
    {"t_s", 6}, {"sc_uS", 6}, {"tonic_uS", 6}, {"phasic_uS", 6}, {"driver", 6}};

// The evenly spaced time axis the decomposition needs: t_0 + i / rate.
class Grid {
 public:
  explicit Grid(double rate_hz) : rate_hz_(rate_hz) {}
  bool known() const { return rate_hz_ > 0.0; }
  double rate_hz() const { return rate_hz_; }
  // Checks sample i's time (the first sets t_0; with no rate yet, the second sets it).
  void check(std::size_t i, double t_s, const io::Location& where) {
    if (i == 0) {
      t0_ = t_s;
      return;
    }
    if (!known()) {
      if (!(t_s > t0_)) io::fail_data("t_s does not increase", where);
      rate_hz_ = 1.0 / (t_s - t0_);
      if (!io::range::eda_rate.contains(rate_hz_))
        io::fail_data("the first two samples give a rate of " + io::format_general(rate_hz_, 6) +
                          " Hz, outside the " + io::range::eda_rate.describe(),
                      where);
    }
    const double expected = t0_ + static_cast<double>(i) / rate_hz_;
    if (std::abs(t_s - expected) > 0.01 / rate_hz_)
      io::fail_data("t_s = " + io::format_general(t_s, 10) + " is off the " +
                        io::format_general(rate_hz_, 6) + " Hz grid (expected " +
                        io::format_general(expected, 10) +
                        "): the decomposition needs evenly spaced samples",
                    where);
  }

 private:
  double rate_hz_;
  double t0_ = 0.0;
};

}  // namespace

std::size_t track_eda_stream(std::istream& in, const std::string& source, std::ostream& out,
                             const LiveOptions& options) {
  io::CsvStream rows(in, source);
  for (const char* name : {"t_s", "sc_uS"}) rows.header().column_index(name);  // both there
  out << io::CsvWriter(kColumns).text() << std::flush;
  Grid grid(options.rate_hz);
  std::unique_ptr<FixedLagDecomposer> decomposer;
  std::deque<std::pair<double, double>> waiting;  // (t_s, sc_uS) of the samples not yet final
  std::size_t count = 0;
  const auto write = [&](const std::vector<FinalSample>& final) {
    io::CsvWriter w(kColumns, false);
    for (const FinalSample& f : final) {
      const auto [t, sc] = waiting.front();
      waiting.pop_front();
      w.add(t).add(sc).add(f.tonic_uS).add(f.phasic_uS).add(f.driver);
      w.end_row();
    }
    rows.answer(out, w.text());
  };
  while (const std::optional<io::CsvTable> row = rows.next()) {
    const double t = row->numbers("t_s", io::range::time).front();
    const double sc = row->numbers("sc_uS", io::range::skin_conductance).front();
    grid.check(count++, t, {source, rows.line()});
    waiting.emplace_back(t, sc);
    if (!decomposer) {
      if (!grid.known()) {  // the first row, without a given rate
        rows.answer(out, "");
        continue;
      }
      decomposer = std::make_unique<FixedLagDecomposer>(grid.rate_hz(), options.cda, options.lag);
      // The rows before the rate was known: none is final yet, all are waiting.
      const std::vector<std::pair<double, double>> earlier(waiting.begin(), waiting.end() - 1);
      for (const auto& [te, sce] : earlier) write(decomposer->push(sce));
    }
    write(decomposer->push(sc));
  }
  if (count == 0) io::fail_data("no samples in the input", {source});
  if (!decomposer)
    io::fail_data("one sample: the rate is unknown (give it, or more samples)", {source});
  write(decomposer->finish());
  return count;
}

}  // namespace saferoute::eda
