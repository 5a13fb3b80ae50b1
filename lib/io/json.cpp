#include "io/json.hpp"

#include <cmath>

#include "io/file.hpp"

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
}  // namespace

Json parse_json(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const std::size_t cut = what.find("syntax error");
    fail_data("invalid JSON: " + (cut == std::string::npos ? what : what.substr(cut)),
              offset_to_location(text, e.byte, source));
  }
}

Json read_json(const std::string& path) {
  return parse_json(read_text(path), display_name(path));
}

void write_json(const std::string& path, const Json& document) {
  write_text(path, document.dump(2) + "\n");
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

}  // namespace saferoute::io
