// libFuzzer target: model.json.
#include "fuzz_document.hpp"
#include "model/model_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_document(data, size, [](const saferoute::io::Json& d) {
    saferoute::model::model_from_json(d, "fuzz");
  });
}
