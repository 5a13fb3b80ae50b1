// libFuzzer target: a path document read back as an initial guess (path-plan --initial).
#include "fuzz_document.hpp"
#include "plan/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_document(data, size, [](const saferoute::io::Json& d) {
    saferoute::plan::guess_from_path(d, "fuzz", 12, 2);
  });
}
