// JSON documents through nlohmann-json, with errors that name file, line and column.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "io/error.hpp"

namespace saferoute::io {

// Keys are written sorted, so documents are byte-for-byte deterministic.
using Json = nlohmann::json;

// Parses `text`; Error(data) with the line and column of a syntax error.
Json parse_json(const std::string& text, const std::string& source);
// Reads `path` ("-" for stdin) and parses it.
Json read_json(const std::string& path);
// Writes pretty-printed JSON (2-space indent, trailing newline) atomically.
void write_json(const std::string& path, const Json& document);

// Typed access that names the document and the JSON pointer of a bad member.
const Json& require_member(const Json& object, const std::string& key, const std::string& source,
                           const std::string& pointer = "");
double require_number(const Json& object, const std::string& key, const std::string& source,
                      const std::string& pointer = "");

}  // namespace saferoute::io
