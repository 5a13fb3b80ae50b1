// libFuzzer target: path-plan's problem document.
#include "fuzz_document.hpp"
#include "plan/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_document(data, size, [](const saferoute::io::Json& d) {
    saferoute::plan::problem_from_json(d, "fuzz");
  });
}
