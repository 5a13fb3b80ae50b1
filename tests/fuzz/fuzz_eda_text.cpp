// libFuzzer target: a delimited text export as eda-preprocess reads one (eda/text_export:
// header or none, units rows, trailing separators, columns by name or number, a marker
// column), the first byte choosing the layout options.
#include "eda/recording.hpp"
#include "fuzz_file.hpp"
#include "io/error.hpp"
#include "io/log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace saferoute;
  io::logger().set_quiet(true);
  if (size == 0) return 0;
  eda::ReadOptions options;
  options.format = eda::RecordingFormat::csv;
  const std::uint8_t choice = data[0];
  options.no_header = (choice & 1) != 0;
  if (choice & 2) options.column = "2";
  if (choice & 4) options.time_column = "1";
  if (choice & 8) options.events_column = "3";
  if (choice & 16) options.rate_hz = 100.0;
  if (choice & 32) options.sc_unit = eda::parse_conductance_unit("kOhm");
  try {
    eda::read_recording(fuzzing::scratch_file(data + 1, size - 1, ".csv"), options);
  } catch (const io::Error&) {  // bad data is reported, never a crash
  }
  return 0;
}
