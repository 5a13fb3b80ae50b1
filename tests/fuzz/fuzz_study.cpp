// libFuzzer target: study.json.
#include "experiment/study.hpp"
#include "fuzz_document.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_document(data, size, [](const saferoute::io::Json& d) {
    saferoute::experiment::study_from_json(d, "fuzz");
  });
}
