#include "formats/edf.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/error.hpp"

namespace saferoute::formats {
namespace {

constexpr std::size_t kFixedPart = 256;  // bytes of the header before the signals'
constexpr long long kMostSignals = 4096;
constexpr long long kMostSamplesPerRecord = 10'000'000;

const std::string_view kEdfVersion = "0       ";
const std::string_view kBdfVersion =
    "\xff"
    "BIOSEMI";

std::string_view trimmed(std::string_view field) {
  while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
  while (!field.empty() && (field.back() == ' ' || field.back() == '\0')) field.remove_suffix(1);
  return field;
}

// A field of the header: `width` bytes at `offset`, named for messages.
struct Field {
  std::string_view header;
  const std::string& source;

  [[noreturn]] void fail(const std::string& name, std::string_view text,
                         const std::string& why) const {
    io::fail_data("EDF header: " + name + " '" + std::string(trimmed(text)) + "' " + why, {source});
  }
  long long integer(std::size_t offset, std::size_t width, const std::string& name,
                    long long lowest, long long highest) const {
    const std::string_view text = header.substr(offset, width), t = trimmed(text);
    long long value = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
      fail(name, text, "is not an integer");
    if (value < lowest || value > highest)
      fail(name, text, "is outside " + std::to_string(lowest) + " to " + std::to_string(highest));
    return value;
  }
  double real(std::size_t offset, std::size_t width, const std::string& name) const {
    const std::string_view text = header.substr(offset, width);
    std::string_view t = trimmed(text);
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size() || !std::isfinite(value))
      fail(name, text, "is not a finite number");
    return value;
  }
};

}  // namespace

bool looks_like_edf(std::string_view start) {
  return start.starts_with(kEdfVersion) || start.starts_with(kBdfVersion);
}

EdfHeader check_edf_header(std::string_view header, std::uint64_t file_size,
                           const std::string& source) {
  if (header.size() < kFixedPart || file_size < kFixedPart)
    io::fail_data("shorter than an EDF header (256 bytes)", {source});
  if (!looks_like_edf(header))
    io::fail_data("not an EDF or BDF file: its version field is neither '0' nor BDF's", {source});
  EdfHeader h;
  h.bdf = header.starts_with(kBdfVersion);
  const Field f{header, source};
  const long long signals = f.integer(252, 4, "the number of signals", 1, kMostSignals);
  const auto header_bytes = static_cast<std::uint64_t>(kFixedPart * (signals + 1));
  f.integer(184, 8, "the header size", static_cast<long long>(header_bytes),
            static_cast<long long>(header_bytes));
  if (file_size < header_bytes || header.size() < header_bytes)
    io::fail_data("EDF header: shorter than its " + std::to_string(signals) + " signals' " +
                      std::to_string(header_bytes) + " bytes (truncated?)",
                  {source});
  const long long stated_records = f.integer(236, 8, "the number of records", -1, 1LL << 40);
  h.record_duration_s = f.real(244, 8, "the record duration");
  if (!(h.record_duration_s > 0.0))
    f.fail("the record duration", header.substr(244, 8), "is not above 0 s");

  // The signals' fields, each an array of `signals` fields of one width, in this order.
  const auto n = static_cast<std::size_t>(signals);
  const std::size_t physical_min = kFixedPart + n * (16 + 80 + 8),
                    physical_max = physical_min + n * 8;
  const std::size_t digital_min = physical_max + n * 8, digital_max = digital_min + n * 8;
  const std::size_t samples = digital_max + n * 8 + n * 80;
  const long long digital_limit = h.bdf ? (1LL << 23) : (1LL << 15);
  std::uint64_t record_bytes = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::string which = " of signal " + std::to_string(s + 1);
    const double p0 = f.real(physical_min + 8 * s, 8, "the physical minimum" + which);
    const double p1 = f.real(physical_max + 8 * s, 8, "the physical maximum" + which);
    if (p0 == p1)
      f.fail("the physical range" + which, header.substr(physical_min + 8 * s, 8), "has no width");
    const long long d0 = f.integer(digital_min + 8 * s, 8, "the digital minimum" + which,
                                   -digital_limit, digital_limit - 1);
    f.integer(digital_max + 8 * s, 8, "the digital maximum" + which, d0 + 1, digital_limit - 1);
    h.samples_per_record.push_back(
        f.integer(samples + 8 * s, 8, "the samples per record" + which, 1, kMostSamplesPerRecord));
    record_bytes += static_cast<std::uint64_t>(h.samples_per_record.back()) * (h.bdf ? 3 : 2);
  }
  const std::uint64_t whole_records = (file_size - header_bytes) / record_bytes;
  if (whole_records == 0) io::fail_data("no complete data record after the EDF header", {source});
  if (stated_records >= 0 && static_cast<std::uint64_t>(stated_records) > whole_records) {
    io::fail_data("the EDF header states " + std::to_string(stated_records) +
                      " data records, the file holds " + std::to_string(whole_records) +
                      " (truncated?)",
                  {source});
  }
  h.records = stated_records >= 0 ? stated_records : static_cast<long long>(whole_records);
  return h;
}

EdfHeader read_edf_header(const std::string& path) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw io::Error(io::ExitCode::no_input, "cannot read: " + ec.message(), {path});
  std::ifstream in(path, std::ios::binary);
  std::string header(kFixedPart, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header.size()));
  header.resize(static_cast<std::size_t>(in.gcount()));
  if (header.size() == kFixedPart && looks_like_edf(header)) {
    // The signals' part, as long as the header says (checked by check_edf_header).
    const Field f{header, path};
    const long long signals = f.integer(252, 4, "the number of signals", 1, kMostSignals);
    std::string rest(kFixedPart * static_cast<std::size_t>(signals), '\0');
    in.read(rest.data(), static_cast<std::streamsize>(rest.size()));
    header.append(rest.data(), static_cast<std::size_t>(in.gcount()));
  }
  return check_edf_header(header, size, path);
}

}  // namespace saferoute::formats
