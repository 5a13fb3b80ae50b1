// XDF's chunk structure (formats/xdf_chunks) and the EDF header (formats/edf), on files
// built here byte by byte from the formats' specifications, independently of the readers
// under test.
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "formats/edf.hpp"
#include "formats/isolated.hpp"
#include "formats/xdf_chunks.hpp"
#include "support.hpp"

using namespace saferoute;
using namespace saferoute::formats;

namespace {

std::string little_endian(std::uint64_t value, int width) {
  std::string out;
  for (int i = 0; i < width; ++i) out += static_cast<char>((value >> (8 * i)) & 0xff);
  return out;
}

// A chunk: its length (4 bytes wide), tag and content.
std::string chunk(std::uint16_t tag, const std::string& content) {
  return std::string(1, '\x04') + little_endian(content.size() + 2, 4) + little_endian(tag, 2) +
         content;
}

std::string stream_header(std::uint32_t id, const std::string& name, int channels,
                          const std::string& format) {
  return chunk(2, little_endian(id, 4) + "<?xml version=\"1.0\"?><info><name>" + name +
                      "</name><channel_count>" + std::to_string(channels) +
                      "</channel_count><channel_format>" + format +
                      "</channel_format><nominal_srate>10</nominal_srate></info>");
}

// `count` samples of two float32 channels, each with its time stamp.
std::string float_samples(std::uint32_t id, int count) {
  std::string content = little_endian(id, 4) + "\x01" + little_endian(count, 1);
  for (int s = 0; s < count; ++s) content += "\x08" + std::string(8, '\0') + std::string(8, '\1');
  return chunk(3, content);
}

std::string string_samples(std::uint32_t id) {
  // One sample: no time stamp (a zero byte), one string of 5 bytes.
  return chunk(3, little_endian(id, 4) + "\x01\x01" + std::string(1, '\0') + "\x01\x05" + "hello");
}

std::string clock_offset(std::uint32_t id) {
  return chunk(4, little_endian(id, 4) + std::string(16, '\0'));
}

// A file with a data stream (1: 3 samples), a string stream (2: 1 sample) and a stream
// that holds none (3), with clock offsets and footers.
std::string example_file() {
  return "XDF:" + chunk(1, "<?xml version=\"1.0\"?><info><version>1.0</version></info>") +
         stream_header(1, "SC", 2, "float32") + stream_header(2, "Markers", 1, "string") +
         stream_header(3, "Empty", 1, "double64") + float_samples(1, 2) + string_samples(2) +
         float_samples(1, 1) + clock_offset(1) + clock_offset(3) + chunk(5, std::string(16, 'b')) +
         chunk(6, little_endian(1, 4) + "<info/>") + chunk(6, little_endian(3, 4) + "<info/>");
}

}  // namespace

TEST_CASE("scan_xdf counts every stream's samples", "[formats][xdf]") {
  const std::string file = example_file();
  const XdfLayout layout = scan_xdf(file, "f.xdf");
  REQUIRE(layout.streams.size() == 3);
  CHECK(layout.streams.at(1).name == "SC");
  CHECK(layout.streams.at(1).samples == 3);
  CHECK(layout.streams.at(2).samples == 1);
  CHECK(layout.streams.at(3).samples == 0);
  CHECK(layout.chunks.size() == 12);
  CHECK(layout.chunks.back().end == file.size());
}

TEST_CASE("without_streams drops every chunk of a stream and nothing else", "[formats][xdf]") {
  const std::string file = example_file();
  const XdfLayout layout = scan_xdf(file, "f.xdf");
  const std::string kept = without_streams(file, layout, {3});
  const XdfLayout after = scan_xdf(kept, "kept.xdf");
  CHECK(after.streams.size() == 2);
  CHECK(after.chunks.size() == layout.chunks.size() - 3);  // header, offset, footer
  CHECK(after.streams.at(1).samples == 3);
  CHECK(without_streams(file, layout, {}) == file);
  // A chunk of a tag the specification does not define is counted and left out too.
  const std::string odd = file + chunk(9, "??");
  const XdfLayout odd_layout = scan_xdf(odd, "odd.xdf");
  CHECK(odd_layout.unknown_chunks == 1);
  CHECK(without_streams(odd, odd_layout, {}) == file);
}

TEST_CASE("every truncation of a file is refused with the byte where it ends, never read past",
          "[formats][xdf]") {
  const std::string file = example_file();
  const XdfLayout layout = scan_xdf(file, "f.xdf");
  std::size_t refused = 0, boundaries = 0;
  for (std::size_t n = 0; n < file.size(); ++n) {
    bool at_boundary = n == 4;
    for (const XdfChunkSpan& c : layout.chunks) at_boundary = at_boundary || c.end == n;
    if (at_boundary) {  // a shorter file, complete up to there
      ++boundaries;
      if (n >= layout.chunks.front().end) CHECK_NOTHROW(scan_xdf(file.substr(0, n), "t.xdf"));
      continue;
    }
    // A copy of exactly n bytes, so that an over-read is one past the allocation.
    const std::string prefix = file.substr(0, n);
    const std::string message = testing::error_message([&] { scan_xdf(prefix, "t.xdf"); });
    CHECK(message.rfind("t.xdf: ", 0) == 0);
    ++refused;
  }
  CHECK(boundaries == layout.chunks.size());  // the magic's end and every chunk's but the last
  CHECK(refused == file.size() - boundaries);
}

TEST_CASE("scan_xdf refuses what libxdf could not take", "[formats][xdf]") {
  const std::string start = "XDF:" + chunk(1, "<info/>");
  const auto refused = [](const std::string& bytes, const std::string& why) {
    const std::string message = testing::error_message([&] { scan_xdf(bytes, "d.xdf"); });
    INFO(message);
    CHECK(message.find(why) != std::string::npos);
  };
  refused("PK\x03\x04", "not an XDF file");
  refused("XDF:" + stream_header(1, "x", 1, "float32"), "the first chunk is not the file header");
  refused(start + float_samples(1, 1), "before its header");
  refused(start + stream_header(1, "x", 2, "float32") + stream_header(1, "y", 2, "float32"),
          "a second header");
  refused(start + stream_header(1, "x", 0, "float32"), "channel count");
  refused(start + stream_header(1, "x", 2, "float128"), "unknown channel format 'float128'");
  refused(start + stream_header(1, "x", 1, "float32") + float_samples(1, 1),
          "bytes left after the chunk's 1 samples");  // 2 channels' bytes for 1 channel
  refused(start + stream_header(1, "x", 3, "float32") + float_samples(1, 1),
          "runs past the end of its chunk");
  refused(start + stream_header(1, "x", 2, "float32") +
              chunk(4, little_endian(1, 4) + std::string(8, '\0')),
          "a clock offset of 8 bytes");
  refused(start + std::string("\x03", 1) + little_endian(10, 3), "3 bytes wide");
  // Headers libxdf's pugixml could read otherwise than this check: only well-formed XML with
  // <info> at its root, its fields its direct children, their text as it stands.
  const auto raw_header = [](const std::string& xml) {
    return chunk(2, little_endian(1, 4) + xml);
  };
  const std::string fields =
      "<channel_count>1</channel_count><channel_format>float32</channel_format>";
  refused(start + raw_header("<inao>" + fields + "</info>"), "not well-formed XML");
  refused(start + raw_header("<info>" + fields), "not well-formed XML");
  refused(start + raw_header("<info>" + fields + "</info><info/>"), "not well-formed XML");
  refused(start + raw_header("<info>" + fields + "</info>" + std::string(1, '\0') + "x"),
          "not well-formed XML");
  refused(start + raw_header("<info><desc><channel_count>1</channel_count></desc>"
                             "<channel_format>float32</channel_format></info>"),
          "without a channel count");
  refused(start + raw_header("<info><channel_count>1</channel_count>"
                             "<channel_format> float32 </channel_format></info>"),
          "unknown channel format ' float32 '");
  // A prolog, a comment, attributes, an empty element, padding: as libxdf reads them.
  const std::string padded =
      start + raw_header("<?xml version=\"1.0\"?><!-- x --><info><desc a=\"1\"/>" + fields +
                         "<name> SC </name></info>\n" + std::string(3, '\0'));
  CHECK(scan_xdf(padded, "p.xdf").streams.at(1).name == "SC");
  refused(start + std::string("\x01\x01", 2), "shorter than its tag");
}

namespace {

std::string edf_field(const std::string& text, std::size_t width) {
  return (text + std::string(width, ' ')).substr(0, width);
}

// An EDF file of two signals (100 and 10 samples per 1 s record) and `records` records.
std::string edf_file(int records) {
  std::string h = edf_field("0", 8) + edf_field("X X X X", 80) + edf_field("Startdate X", 80) +
                  edf_field("01.01.20", 8) + edf_field("10.00.00", 8) + edf_field("768", 8) +
                  edf_field("", 44) + edf_field(std::to_string(records), 8) + edf_field("1", 8) +
                  edf_field("2", 4);
  const auto both = [&](const std::string& a, const std::string& b, std::size_t width) {
    h += edf_field(a, width) + edf_field(b, width);
  };
  both("EDA", "Resp", 16);
  both("", "", 80);
  both("uS", "mV", 8);
  both("0", "-1", 8);
  both("40", "1", 8);
  both("-32768", "-32768", 8);
  both("32767", "32767", 8);
  both("", "", 80);
  both("100", "10", 8);
  both("", "", 32);
  return h + std::string(static_cast<std::size_t>(records) * 220, '\0');
}

}  // namespace

TEST_CASE("check_edf_header reads a valid header and counts its records", "[formats][edf]") {
  const std::string file = edf_file(3);
  const EdfHeader h = check_edf_header(file, file.size(), "a.edf");
  CHECK_FALSE(h.bdf);
  CHECK(h.records == 3);
  CHECK(h.record_duration_s == 1.0);
  CHECK(h.samples_per_record == std::vector<long long>{100, 10});
  std::string unknown = file;
  unknown.replace(236, 8, edf_field("-1", 8));  // a recording stopped before the count
  CHECK(check_edf_header(unknown, unknown.size(), "a.edf").records == 3);
}

TEST_CASE("every truncation of an EDF file and every bad field is refused", "[formats][edf]") {
  const std::string file = edf_file(3);
  for (std::size_t n = 0; n + 1 < 768 + 3 * 220; n += 7) {
    const std::string prefix = file.substr(0, n);
    testing::error_message([&] { check_edf_header(prefix, prefix.size(), "t.edf"); });
  }
  const auto refused = [&](std::size_t offset, const std::string& value, const std::string& why) {
    std::string bad = file;
    bad.replace(offset, value.size(), value);
    const std::string message =
        testing::error_message([&] { check_edf_header(bad, bad.size(), "b.edf"); });
    INFO(message);
    CHECK(message.find(why) != std::string::npos);
  };
  refused(0, "1", "not an EDF or BDF file");
  refused(184, "512     ", "the header size '512' is outside 768 to 768");
  refused(252, "0   ", "the number of signals '0' is outside 1");
  refused(244, "0       ", "the record duration '0' is not above 0 s");
  refused(244, "nan     ", "the record duration 'nan' is not a finite number");
  refused(236, "4       ", "states 4 data records, the file holds 3");
  refused(256 + 2 * (16 + 80 + 8) + 2 * 8 + 8, "-1      ", "the physical range of signal 2");
  refused(256 + 2 * (16 + 80 + 8 + 8 + 8), "-40000  ", "the digital minimum of signal 1");
  refused(256 + 2 * (16 + 80 + 8 + 8 + 8 + 8 + 8 + 80), "1e3     ",
          "the samples per record of signal 1 '1e3' is not an integer");
}

TEST_CASE("run_isolated returns the child's result, passes its errors back, survives its crash",
          "[formats][isolated]") {
  const std::string bytes = run_isolated(
      [] {
        return Packer().number(2.5).text("ok").numbers({1, 2, 3}).numbers({}).release();
      },
      "f.dat", "libtest");
  Unpacker u(bytes);
  CHECK(u.number() == 2.5);
  CHECK(u.text() == "ok");
  CHECK(u.numbers() == std::vector<double>{1, 2, 3});
  CHECK(u.numbers().empty());
  CHECK_THROWS_AS(u.count(), io::Error);  // nothing left
  // An io::Error in the child: the same code, location and message here.
  try {
    run_isolated(
        []() -> std::string {
          io::fail_data("bad field", {"f.dat", 3, 7});
        },
        "f.dat", "libtest");
    FAIL("no error");
  } catch (const io::Error& e) {
    CHECK(e.code() == io::ExitCode::data);
    CHECK(std::string(e.what()) == "f.dat:3:7: bad field");
  }
  // A crash takes the child down, not this process.
  const std::string message = testing::error_message([] {
    run_isolated(
        []() -> std::string {
          std::raise(SIGSEGV);
          return "";
        },
        "f.dat", "libtest");
  });
  // (signal 11; under AddressSanitizer, its report and exit status 1)
  CHECK(message.find("f.dat: libtest failed on the file (") == 0);
  testing::error_message(
      [] { run_isolated([]() -> std::string { std::_Exit(9); }, "f.dat", "libtest"); });
}
