// libFuzzer target: the JSON parser and its error locations.
#include "fuzz_document.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_document(data, size,
                       [](const saferoute::io::Json& d) { saferoute::io::json_text(d, "-"); });
}
