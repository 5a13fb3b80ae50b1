// libFuzzer target: an XDF file through our chunk check and the plugin's libxdf
// (formats::read_xdf), as eda-preprocess and feature-extract read one.
#include "formats/xdf.hpp"
#include "fuzz_file.hpp"
#include "io/error.hpp"
#include "io/log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace saferoute;
  io::logger().set_quiet(true);
  try {
    formats::read_xdf(fuzzing::scratch_file(data, size, ".xdf"));
  } catch (const io::Error&) {  // bad data is reported, never a crash
  }
  return 0;
}
