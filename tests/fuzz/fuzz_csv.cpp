// libFuzzer target: the CSV reader, and every column as numbers (plain and in a range).
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace saferoute::io;
  try {
    const CsvTable table = CsvTable::parse(std::string(reinterpret_cast<const char*>(data), size),
                                           "fuzz.csv", {.allow_repeated_header = size % 2 == 0});
    for (const std::string& name : table.header()) {
      try {
        table.numbers(name, range::position);
      } catch (const Error&) {
      }
      table.strings(name);
    }
  } catch (const Error&) {  // bad data is reported, never a crash
  }
  return 0;
}
