#include "io/json.hpp"

#include <cmath>
#include <optional>

#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/output.hpp"

namespace saferoute::io {

namespace {
// nlohmann reports a byte offset; people want a line and a column.
Location offset_to_location(const std::string& text, std::size_t offset,
                            const std::string& source) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i + 1 < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {source, line, column};
}

// The JSON pointer of the first non-finite number in `document`, if there is one.
std::optional<std::string> first_non_finite(const Json& document) {
  if (document.is_number_float() && !std::isfinite(document.get<double>())) return "";
  if (!document.is_structured()) return std::nullopt;
  std::size_t index = 0;
  for (const auto& item : document.items()) {
    const std::string key = document.is_array() ? std::to_string(index++) : item.key();
    if (auto below = first_non_finite(item.value())) return "/" + key + *below;
  }
  return std::nullopt;
}

// Builds the document as nlohmann's own parser does, but keeps the position of every
// failure: nlohmann reports a number that overflows a double (out_of_range 406) without
// one.
class LocatingParser : public nlohmann::detail::json_sax_dom_parser<Json> {
 public:
  LocatingParser(Json& result, const std::string& text, const std::string& source)
      : json_sax_dom_parser(result), text_(text), source_(source) {}

  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& e) {
    const std::string what = e.what();
    const std::size_t cut = what.find("syntax error");
    if (cut != std::string::npos)
      fail_data("invalid JSON: " + what.substr(cut), offset_to_location(text_, position, source_));
    // The lexer has read the whole number: point at its first character.
    const std::size_t start = position >= token.size() ? position - token.size() + 1 : position;
    fail_data("number out of range: '" + token + "'", offset_to_location(text_, start, source_));
  }

 private:
  const std::string& text_;
  const std::string& source_;
};

}  // namespace

Json parse_json(const std::string& text, const std::string& source) {
  Json document;
  LocatingParser parser(document, text, source);
  Json::sax_parse(text, &parser);
  return document;
}

Json read_json(const std::string& path) {
  return parse_json(read_text(path), display_name(path));
}

std::string json_text(const Json& document, const std::string& path) {
  if (const auto pointer = first_non_finite(document)) {
    throw Error(ExitCode::software, "refusing to write a non-finite number at '" + *pointer + "'",
                {display_name(path, true)});
  }
  return document.dump(2) + "\n";
}

void write_json(const std::string& path, const Json& document) {
  write_text(path, json_text(document, path));
}

const Json& require_member(const Json& object, const std::string& key, const std::string& source,
                           const std::string& pointer) {
  if (!object.is_object() || !object.contains(key)) {
    fail_data("missing member '" + pointer + "/" + key + "'", {source});
  }
  return object[key];
}

double require_number(const Json& object, const std::string& key, const std::string& source,
                      const std::string& pointer) {
  const Json& value = require_member(object, key, source, pointer);
  if (!value.is_number() || !std::isfinite(value.get<double>())) {
    fail_data("'" + pointer + "/" + key + "' must be a finite number", {source});
  }
  return value.get<double>();
}

void JsonReader::fail(const std::string& pointer, const std::string& what) const {
  fail_data("'" + pointer + "' " + what, {source});
}

const Json& JsonReader::member(const Json& object, const std::string& key,
                               const std::string& pointer) const {
  return require_member(object, key, source, pointer);
}

double JsonReader::number(const Json& value, const std::string& pointer) const {
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    fail(pointer, "must be a finite number");
  return value.get<double>();
}

double JsonReader::number(const Json& value, const std::string& pointer, const Range& range) const {
  const double v = number(value, pointer);
  if (!range.contains(v))
    fail(pointer, "= " + format_general(v, 6) + " is outside the " + range.describe());
  return v;
}

double JsonReader::positive(const Json& value, const std::string& pointer) const {
  const double v = number(value, pointer);
  if (!(v > 0.0)) fail(pointer, "must be positive");
  return v;
}

double JsonReader::positive(const Json& value, const std::string& pointer,
                            const Range& range) const {
  number(value, pointer, range);
  return positive(value, pointer);
}

int JsonReader::integer(const Json& value, const std::string& pointer, int min, int max) const {
  if (!value.is_number_integer() || value.get<long long>() < min || value.get<long long>() > max)
    fail(pointer, "must be an integer " + std::to_string(min) + " to " + std::to_string(max));
  return value.get<int>();
}

std::vector<double> JsonReader::numbers(const Json& value, const std::string& pointer,
                                        std::size_t size) const {
  if (!value.is_array() || (size > 0 && value.size() != size)) {
    fail(pointer, size > 0 ? "must be an array of " + std::to_string(size) + " numbers"
                           : "must be an array of numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i)
    out.push_back(number(value[i], pointer + "/" + std::to_string(i)));
  return out;
}

std::vector<double> JsonReader::numbers(const Json& value, const std::string& pointer,
                                        std::size_t size, const Range& range) const {
  std::vector<double> out = numbers(value, pointer, size);
  for (std::size_t i = 0; i < out.size(); ++i)
    number(value[i], pointer + "/" + std::to_string(i), range);
  return out;
}

void JsonReader::only_members(const Json& object, std::initializer_list<const char*> known,
                              const std::string& pointer) const {
  if (!object.is_object()) fail(pointer.empty() ? "/" : pointer, "must be a JSON object");
  for (const auto& item : object.items()) {
    bool listed = false;
    for (const char* k : known) listed = listed || item.key() == k;
    if (!listed) fail(pointer + "/" + item.key(), "is not a known member");
  }
}

}  // namespace saferoute::io
