// The shared body of the JSON targets: parse the input, hand it to one document reader,
// and accept only io::Error (bad data) as a failure. Anything else that escapes (a
// nlohmann or standard exception, a crash) is what libFuzzer reports.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/json.hpp"

template <class Read>
int fuzz_document(const std::uint8_t* data, std::size_t size, Read&& read) {
  try {
    const saferoute::io::Json document =
        saferoute::io::parse_json(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    read(document);
  } catch (const saferoute::io::Error&) {
  }
  return 0;
}
