#include <bit>
#include <catch2/catch.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "io/time_axis.hpp"
#include "support.hpp"

using saferoute::io::CsvTable;
using saferoute::io::CsvWriter;
using saferoute::io::Error;
using saferoute::io::ExitCode;
using saferoute::io::format_fixed;
using saferoute::testing::error_message;

TEST_CASE("CSV: header, comments, CRLF, quotes and spaces", "[io][csv]") {
  const CsvTable t = CsvTable::parse(
      "# exported by X\n# rate 32\nt_s, sc_uS,\"note\"\r\n0, 1.5,\"a, b\"\r\n\n0.5,2,\"say "
      "\"\"hi\"\"\"\n",
      "f.csv");
  REQUIRE(t.header() == std::vector<std::string>{"t_s", "sc_uS", "note"});
  REQUIRE(t.rows() == 2);
  CHECK(t.numbers("sc_uS") == std::vector<double>{1.5, 2.0});
  CHECK(t.cell(0, 2) == "a, b");
  CHECK(t.cell(1, 2) == "say \"hi\"");
  CHECK(t.location(1, 1).line == 6);
  CHECK(t.location(1, 1).column == 5);
}

TEST_CASE("CSV: numbers are strict", "[io][csv]") {
  const CsvTable t = CsvTable::parse("a,b\n1,abc\n2,\n3,nan\n4,inf\n+5,1e3\n6,1.5x\n", "f.csv");
  CHECK(error_message([&] { t.numbers("b"); }) == "f.csv:2:3: not a number: 'abc'");
  const CsvTable empty = CsvTable::parse("a,b\n1,\n", "f.csv");
  CHECK(error_message([&] { empty.numbers("b"); }) ==
        "f.csv:2:3: empty field where a number is expected");
  const CsvTable nan = CsvTable::parse("a\nnan\n", "f.csv");
  CHECK(error_message([&] { nan.numbers("a"); }) == "f.csv:2:1: non-finite value 'nan'");
  CHECK(std::isnan(nan.numbers("a", true)[0]));
  const CsvTable inf = CsvTable::parse("a\n-inf\n", "f.csv");
  CHECK_THROWS_AS(inf.numbers("a"), Error);
  const CsvTable plus = CsvTable::parse("a,b\n+5,1e3\n", "f.csv");
  CHECK(plus.numbers("a")[0] == 5.0);
  CHECK(plus.numbers("b")[0] == 1000.0);
  const CsvTable trailing = CsvTable::parse("a\n1.5x\n", "f.csv");
  CHECK(error_message([&] { trailing.numbers("a"); }) == "f.csv:2:1: not a number: '1.5x'");
}

TEST_CASE("CSV: structural errors name line and column", "[io][csv]") {
  CHECK(error_message([] { CsvTable::parse("a,b\n1,2,3\n", "f.csv"); }) ==
        "f.csv:2:5: expected 2 fields, found 3");
  CHECK(error_message([] { CsvTable::parse("a,b\n1\n", "f.csv"); }) ==
        "f.csv:2:2: expected 2 fields, found 1");
  CHECK(error_message([] { CsvTable::parse("a,a\n", "f.csv"); }) ==
        "f.csv:1:3: duplicate column 'a' in header");
  CHECK(error_message([] { CsvTable::parse("a,,b\n", "f.csv"); }) ==
        "f.csv:1:3: empty column name in header");
  CHECK(error_message([] { CsvTable::parse("# only a comment\n\n", "f.csv"); }) ==
        "f.csv: no header row (empty input)");
  CHECK(error_message([] { CsvTable::parse("a\n\"open\n", "f.csv"); }) ==
        "f.csv:2:1: unterminated quoted field");
  const CsvTable t = CsvTable::parse("t_s,x\n1,2\n", "f.csv");
  CHECK(error_message([&] { t.column_index("y_m"); }) ==
        "f.csv:1: missing column 'y_m' (columns: t_s, x)");
}

TEST_CASE("CSV: repeated headers only when asked", "[io][csv]") {
  const std::string stream = "a,b\n1,2\na,b\n3,4\n";
  CHECK_THROWS_AS(CsvTable::parse(stream, "s").numbers("a"), Error);
  const CsvTable t = CsvTable::parse(stream, "s", {.allow_repeated_header = true});
  CHECK(t.numbers("a") == std::vector<double>{1, 3});
}

TEST_CASE("format_fixed is compact and deterministic", "[io][csv]") {
  CHECK(format_fixed(1.5, 3) == "1.5");
  CHECK(format_fixed(2.0, 6) == "2");
  CHECK(format_fixed(-0.00001, 3) == "0");
  CHECK(format_fixed(0.03125, 6) == "0.03125");
  CHECK(format_fixed(-12.3456789, 4) == "-12.3457");
  CHECK(format_fixed(100.0, 0) == "100");
}

// The reference: the C library's correctly rounded fixed notation, trimmed as documented.
std::string reference_fixed(double value, int decimals) {
  char buffer[400];
  const auto end =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals).ptr;
  std::string out(buffer, end);
  if (out.find('.') != std::string::npos) {
    while (out.back() == '0') out.pop_back();
    if (out.back() == '.') out.pop_back();
  }
  return out == "-0" ? "0" : out;
}

TEST_CASE("format_fixed's integer path is to_chars's correctly rounded text", "[io][csv]") {
  // Exact ties (1/128 x 10^6 = 7812.5, rounded to even), carries into the whole part,
  // subnormals, values just below and at 2^52 (where the general path takes over).
  std::vector<double> values = {
      0.0078125, 0.0234375, -0.0078125,     0.9999995, 0.99999949999, 1.0 - 1e-17,
      4.9e-324,  -0.0,      0x1p52 - 0.5,   0x1p52,    1e300,         123456789.0000005,
      0.5,       -2.5,      1.000000500001, 0.25,      0.125,         0.375};
  // Around the ties, where the product's rounding error decides; and on both sides of
  // 2^51 / 10^decimals, where the short path for |value| 10^decimals < 2^51 ends.
  for (const double tie : {0.0078125, 0.0234375, 0.25, 0.125, 2.5, 0.9999995}) {
    values.push_back(std::nextafter(tie, 0.0));
    values.push_back(std::nextafter(tie, 1e9));
  }
  for (const double power : {1.0, 10.0, 1e3, 1e6, 1e9, 1e17}) {
    const double edge = 0x1p51 / power;
    for (const double v : {std::nextafter(edge, 0.0), edge, std::nextafter(edge, 1e300)})
      values.push_back(v), values.push_back(v + 0.5 / power);
  }
  std::uint64_t state = 7;
  for (int i = 0; i < 200000; ++i) {  // random bits: every exponent, both signs
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double v = std::bit_cast<double>(state);
    if (std::isfinite(v)) values.push_back(v);
    // and values of the size the tools write, with short and long fractions
    values.push_back(static_cast<double>(state >> 20) / 1e6 - 8e6);
    values.push_back(static_cast<double>(state >> 44) / 1024.0);
  }
  int mismatches = 0;
  for (const double v : values) {
    for (const int decimals : {0, 1, 3, 6, 9, 17}) {
      if (format_fixed(v, decimals) != reference_fixed(v, decimals) && ++mismatches <= 5)
        FAIL_CHECK(v << " at " << decimals << ": " << format_fixed(v, decimals) << " against "
                     << reference_fixed(v, decimals));
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("CsvWriter drained block by block writes the same text as whole", "[io][csv]") {
  CsvWriter whole({{"t_s", 2}, {"v", 3}}), drained({{"t_s", 2}, {"v", 3}});
  std::ostringstream out;
  for (int i = 0; i < 10; ++i) {
    for (CsvWriter* w : {&whole, &drained}) w->add(i * 0.01).add(i * 1.5).end_row();
    if (i % 3 == 0) drained.drain(out);
  }
  drained.drain(out);
  CHECK(drained.text().empty());
  CHECK(drained.rows() == 10);
  CHECK(out.str() == whole.text());
}

TEST_CASE("CsvWriter output reads back", "[io][csv]") {
  CsvWriter w({{"name", 0}, {"t_s", 3}, {"n", 0}});
  w.comment("made by a test");
  w.add("a,b").add(0.1234).add(7);
  w.end_row();
  CsvWriter short_row({{"a", 0}, {"b", 0}});
  CHECK_THROWS_AS(short_row.add("x").end_row(), std::logic_error);
  const CsvTable t = CsvTable::parse(w.text(), "w");
  CHECK(w.text().rfind("# made by a test\n", 0) == 0);
  CHECK(t.cell(0, 0) == "a,b");
  CHECK(t.numbers("t_s")[0] == 0.123);
  CHECK(t.numbers("n")[0] == 7);
}

TEST_CASE("CSV columns within a physical range", "[io][csv]") {
  const CsvTable t = CsvTable::parse("t_s,x_m\n0,1\n1,-2e5\n", "r.csv");
  CHECK(t.numbers("t_s", saferoute::io::range::time) == std::vector<double>{0.0, 1.0});
  CHECK(error_message([&] { t.numbers("x_m", saferoute::io::range::position); }) ==
        "r.csv:3:3: 'x_m' = -200000 is outside the position range -100000 to 100000 m");
}

TEST_CASE("CsvWriter refuses NaN and infinities; an undefined value is an empty cell",
          "[io][csv]") {
  CsvWriter w({{"a", 3}, {"b", 3}});
  w.add(1.0).add(std::optional<double>{});
  w.end_row();
  CHECK(w.text() == "a,b\n1,\n");
  CsvWriter bad({{"a", 3}});
  CHECK(error_message([&] { bad.add(std::numeric_limits<double>::infinity()); },
                      ExitCode::software) ==
        "refusing to write a non-finite value in column 'a', row 1");
}

TEST_CASE("CSV variants: tabs, semicolons with decimal commas", "[io][csv]") {
  const CsvTable tsv = CsvTable::parse("t_s\tsc uS\n0\t1.5\n0.5\t2\n", "a.tsv");
  CHECK(tsv.header() == std::vector<std::string>{"t_s", "sc uS"});
  CHECK(tsv.numbers("sc uS") == std::vector<double>{1.5, 2.0});
  const CsvTable semi = CsvTable::parse("t_s;sc_uS\n0;1,5\n0,5;2\n", "b.csv");
  CHECK(semi.numbers("t_s") == std::vector<double>{0.0, 0.5});
  CHECK(semi.numbers("sc_uS") == std::vector<double>{1.5, 2.0});
  // A comma in the header makes it a comma file, whatever else the lines hold.
  const CsvTable plain = CsvTable::parse("a,b\n1;2,3\n", "c.csv");
  CHECK(plain.strings("a") == std::vector<std::string>{"1;2"});
  // One column: nothing to tell, a comma file.
  CHECK(CsvTable::parse("x\n1\n", "d.csv").numbers("x") == std::vector<double>{1.0});
}

TEST_CASE("one reader times a signal: its t_s column, or a rate for a file without one",
          "[io][csv][time]") {
  using saferoute::io::read_sample_times;
  using saferoute::io::SampleClock;
  const CsvTable timed = CsvTable::parse("t_s,v\n0,1\n500,2\n1000,3\n", "timed.csv");
  const CsvTable untimed = CsvTable::parse("v\n1\n2\n3\n", "untimed.csv");
  SampleClock clock;
  clock.seconds_per_unit = 1e-3;
  CHECK(read_sample_times(timed, clock).t_s == std::vector<double>{0.0, 0.5, 1.0});
  CHECK(error_message([&] { read_sample_times(untimed, clock); }) ==
        "untimed.csv:1: no t_s column: give the sampling rate with --rate");

  clock.rate_hz = 4.0;
  const auto axis = read_sample_times(untimed, clock);
  CHECK(axis.t_s == std::vector<double>{0.0, 0.25, 0.5});
  CHECK(axis.line == std::vector<std::size_t>{2, 3, 4});
  CHECK(error_message([&] { read_sample_times(timed, clock); }, ExitCode::usage) ==
        "timed.csv has a t_s column, which gives the rate: --rate is for files without one");
  clock.offers_replace_time = true;
  CHECK(error_message([&] { read_sample_times(timed, clock); }, ExitCode::usage)
            .find("(add --ignore-time to replace its time stamps by i / rate)") !=
        std::string::npos);
  clock.replace_time = true;
  CHECK(read_sample_times(timed, clock).t_s == std::vector<double>{0.0, 0.25, 0.5});
  clock.rate_hz.reset();
  CHECK(error_message([&] { read_sample_times(timed, clock); }, ExitCode::usage) ==
        "--ignore-time needs --rate");
}
