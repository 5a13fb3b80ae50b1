// JSON documents through nlohmann-json, with errors that name file, line and column.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/error.hpp"
#include "io/ranges.hpp"

namespace saferoute::io {

// Keys are written sorted, so documents are byte-for-byte deterministic.
using Json = nlohmann::json;

// Parses `text`; Error(data) with the line and column of a syntax error.
Json parse_json(const std::string& text, const std::string& source);
// Reads `path` ("-" for stdin) and parses it.
Json read_json(const std::string& path);
// Pretty-printed JSON (2-space indent, trailing newline) to be written to `path`. A NaN or
// an infinity anywhere in `document` is a bug, not data: Error(software) naming `path` and
// the JSON pointer of the number (nlohmann would write it as null).
std::string json_text(const Json& document, const std::string& path);
// Writes json_text(document, path) atomically.
void write_json(const std::string& path, const Json& document);

// Runs `read`, a reader of one document; a nlohmann exception from it (a member of an
// unexpected type that the reader reached unchecked) becomes Error(data) naming `source`.
template <class Read>
auto guard_document(const std::string& source, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    fail_data(std::string("unexpected JSON content: ") + e.what(), {source});
  }
}

// Typed access that names the document and the JSON pointer of a bad member.
const Json& require_member(const Json& object, const std::string& key, const std::string& source,
                           const std::string& pointer = "");
double require_number(const Json& object, const std::string& key, const std::string& source,
                      const std::string& pointer = "");

// Strict, typed reading of one document: every failure is Error(data) naming the source
// and the JSON pointer of the member ("'/limits/max_speed_mps' must be positive").
struct JsonReader {
  std::string source;

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const;
  const Json& member(const Json& object, const std::string& key, const std::string& pointer) const;
  double number(const Json& value, const std::string& pointer) const;
  // A number within `range` (io/ranges.hpp).
  double number(const Json& value, const std::string& pointer, const Range& range) const;
  double positive(const Json& value, const std::string& pointer) const;
  // A positive number within `range`.
  double positive(const Json& value, const std::string& pointer, const Range& range) const;
  int integer(const Json& value, const std::string& pointer, int min, int max) const;
  // An array of finite numbers; `size` 0 accepts any length.
  std::vector<double> numbers(const Json& value, const std::string& pointer,
                              std::size_t size) const;
  std::vector<double> numbers(const Json& value, const std::string& pointer, std::size_t size,
                              const Range& range) const;
  // Fails on a member that is not one of `known` (a misspelt key must not pass unnoticed).
  void only_members(const Json& object, std::initializer_list<const char*> known,
                    const std::string& pointer) const;
};

}  // namespace saferoute::io
