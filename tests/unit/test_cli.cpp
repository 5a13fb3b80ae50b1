#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/tool.hpp"
#include "io/log.hpp"

#include <sys/resource.h>

using namespace saferoute;

namespace {
// What a validator says about `text` ("" when it accepts it).
std::string verdict(const CLI::Validator& v, std::string text) {
  return v(text);
}
}  // namespace

TEST_CASE("numeric options: text, NaN and infinities are said as such", "[cli]") {
  const CLI::Validator rate = cli::within(io::range::eda_rate);
  CHECK(verdict(rate, "32") == "");
  CHECK(verdict(rate, "+1e5") == "");
  CHECK(verdict(rate, "fast") == "not a number: 'fast'");
  CHECK(verdict(rate, "32Hz") == "not a number: '32Hz'");
  CHECK(verdict(rate, "") == "not a number: ''");
  CHECK(verdict(rate, "nan") == "not a finite number: 'nan'");
  CHECK(verdict(rate, "-inf") == "not a finite number: '-inf'");
  CHECK(verdict(rate, "1e-300") ==
        "1e-300 is outside the skin-conductance sampling rate range 1 to 100000 Hz");
  CHECK(verdict(rate, "1e999") ==
        "1e999 is outside the skin-conductance sampling rate range 1 to 100000 Hz");
}

TEST_CASE("numeric options: open and closed lower bounds, integers, seeds", "[cli]") {
  CHECK(verdict(cli::real(0.0, 1.0), "0") == "");
  CHECK(verdict(cli::real(0.0, 1.0, true), "0") == "0 is outside (0, 1]");
  CHECK(verdict(cli::real(0.0, 1.0, true), "1.5") == "1.5 is outside (0, 1]");
  CHECK(verdict(cli::integer(1, 16), "16") == "");
  CHECK(verdict(cli::integer(1, 16), "2.5") == "not an integer: '2.5'");
  CHECK(verdict(cli::integer(1, 16), "17") == "17 is outside 1 to 16");
  CHECK(verdict(cli::seed(), "0") == "");
  CHECK(verdict(cli::seed(), "9223372036854775807") == "");
  CHECK(verdict(cli::seed(), "-1") == "-1 is outside 0 to 9223372036854775807");
  CHECK(verdict(cli::seed(), "99999999999999999999") ==
        "99999999999999999999 is outside 0 to 9223372036854775807");
}

TEST_CASE("unit options: the chosen unit's factor, the first by default, others refused", "[cli]") {
  const auto parse = [](std::vector<std::string> args, double& factor) {
    CLI::App app{"test"};
    cli::add_unit_option(app, "--time-unit", "Unit of t_s", {{"s", 1.0}, {"ms", 1e-3}}, factor);
    std::reverse(args.begin(), args.end());
    app.parse(args);
  };
  double factor = 0.0;
  parse({}, factor);
  CHECK(factor == 1.0);
  parse({"--time-unit", "ms"}, factor);
  CHECK(factor == 1e-3);
  CHECK_THROWS_AS(parse({"--time-unit", "h"}, factor), CLI::ValidationError);
}

TEST_CASE("with --quiet a warning is printed once, without it every time", "[cli][log]") {
  std::ostringstream captured;
  std::streambuf* const saved = std::cerr.rdbuf(captured.rdbuf());
  {
    io::Logger logger("a-tool");
    const io::Logger::Scope installed(logger);
    logger.set_quiet(true);
    io::warn("the same thing");
    io::warn("the same thing");
    io::warn("another thing");
    io::info("progress");
    logger.set_quiet(false);
    io::warn("a loud thing");
    io::warn("a loud thing");
  }
  io::warn("after the run");
  std::cerr.rdbuf(saved);
  const std::string text = captured.str();
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
      ++n;
    return n;
  };
  CHECK(count("a-tool: warning: the same thing") == 1);
  CHECK(count("another thing") == 1);
  CHECK(count("progress") == 0);
  CHECK(count("a loud thing") == 2);
  CHECK(count("saferoute: warning: after the run") == 1);  // the scope restored the default
}

TEST_CASE("the library's option references are spelled as the running tool spells them",
          "[cli][log]") {
  const std::string message =
      "give the rate with " + io::option("rate") + " or use " + io::option("ignore-time");
  CHECK(io::spelled(message) == "give the rate with --rate or use --ignore-time");
  io::Logger logger("feature-extract", {{"rate", "--phasic-rate"}});
  {
    const io::Logger::Scope installed(logger);
    CHECK(io::spelled(message) == "give the rate with --phasic-rate or use --ignore-time");
  }
  CHECK(io::spelled(message) == "give the rate with --rate or use --ignore-time");
  CHECK(io::spelled("no option named") == "no option named");
}

namespace {
[[maybe_unused]] long minor_faults() {  // unused under AddressSanitizer
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}
}  // namespace

TEST_CASE("prefault_heap backs the memory the next allocations are given", "[cli]") {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's allocator quarantines a freed block instead of reusing it.
  WARN("skipped under AddressSanitizer: its allocator does not reuse the block");
#else
  constexpr std::size_t kBytes = std::size_t{8} << 20, kPages = kBytes / 4096;
  saferoute::cli::prefault_heap(kBytes + (std::size_t{1} << 20));
  const long before = minor_faults();
  const std::unique_ptr<char[]> block(new char[kBytes]);
  std::memset(block.get(), 1, kBytes);  // every page touched
  const long faults = minor_faults() - before;
  // Without it, each of the 2048 pages faults on its first touch.
  CHECK(faults < static_cast<long>(kPages / 10));
#endif
}
