// libFuzzer target: an EDF or BDF file (by the input's first byte, as the formats tell
// them apart) through libbiosig, as eda-preprocess reads one.
#include "eda/recording.hpp"
#include "fuzz_file.hpp"
#include "io/error.hpp"
#include "io/log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace saferoute;
  io::logger().set_quiet(true);
  eda::ReadOptions options;
  options.format = eda::RecordingFormat::biosig;
  const bool bdf = size > 0 && data[0] == 0xff;
  try {
    eda::read_recording(fuzzing::scratch_file(data, size, bdf ? ".bdf" : ".edf"), options);
  } catch (const io::Error&) {  // bad data is reported, never a crash
  }
  return 0;
}
