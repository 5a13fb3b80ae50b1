#include "eda/units.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace saferoute::eda {
namespace {

std::string trimmed(std::string_view text) {
  const auto blank = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!text.empty() && blank(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && blank(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return std::string(text);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The micro sign (U+00B5) and the Greek mu (U+03BC) as "u"; the ohm sign (U+2126) and
// Greek capital omega (U+03A9) as "Ohm".
std::string ascii_spelling(std::string s) {
  const std::array<std::pair<std::string_view, std::string_view>, 4> signs = {
      {{"\xC2\xB5", "u"}, {"\xCE\xBC", "u"}, {"\xE2\x84\xA6", "Ohm"}, {"\xCE\xA9", "Ohm"}}};
  for (const auto& [sign, ascii] : signs) {
    for (std::size_t at = s.find(sign); at != std::string::npos; at = s.find(sign, at))
      s.replace(at, sign.size(), ascii);
  }
  return s;
}

using Kind = ConductanceUnit::Kind;

}  // namespace

double ConductanceUnit::to_uS(double value) const {
  if (kind == Kind::conductance) return value * scale;
  return value > 0.0 ? 1e6 / (value * scale) : NAN;
}

bool states_no_unit(std::string_view text) {
  const std::string t = lower(trimmed(text));
  return t.empty() || t == "-" || t == "n/a" || t == "na" || t == "none" || t == "unknown";
}

std::optional<ConductanceUnit> parse_conductance_unit(std::string_view text) {
  const std::string exact = ascii_spelling(trimmed(text));
  // Case matters for the SI prefixes m and M: "mS" is millisiemens, "MOhm" megaohm.
  struct Spelling {
    const char* text;
    ConductanceUnit unit;
  };
  static const Spelling exact_spellings[] = {
      {"uS", {Kind::conductance, 1.0, "uS"}},    {"nS", {Kind::conductance, 1e-3, "nS"}},
      {"mS", {Kind::conductance, 1e3, "mS"}},    {"S", {Kind::conductance, 1e6, "S"}},
      {"Ohm", {Kind::resistance, 1.0, "Ohm"}},   {"kOhm", {Kind::resistance, 1e3, "kOhm"}},
      {"MOhm", {Kind::resistance, 1e6, "MOhm"}}, {"mho", {Kind::conductance, 1e6, "S"}},
      {"umho", {Kind::conductance, 1.0, "uS"}},  {"KOhm", {Kind::resistance, 1e3, "kOhm"}},
  };
  for (const Spelling& s : exact_spellings)
    if (exact == s.text) return s.unit;
  // Words are unambiguous in any case.
  static const Spelling words[] = {
      {"microsiemens", {Kind::conductance, 1.0, "uS"}},
      {"micro siemens", {Kind::conductance, 1.0, "uS"}},
      {"micromho", {Kind::conductance, 1.0, "uS"}},
      {"micromhos", {Kind::conductance, 1.0, "uS"}},
      {"nanosiemens", {Kind::conductance, 1e-3, "nS"}},
      {"millisiemens", {Kind::conductance, 1e3, "mS"}},
      {"siemens", {Kind::conductance, 1e6, "S"}},
      {"ohm", {Kind::resistance, 1.0, "Ohm"}},
      {"ohms", {Kind::resistance, 1.0, "Ohm"}},
      {"kiloohm", {Kind::resistance, 1e3, "kOhm"}},
      {"kiloohms", {Kind::resistance, 1e3, "kOhm"}},
      {"kohm", {Kind::resistance, 1e3, "kOhm"}},
      {"kohms", {Kind::resistance, 1e3, "kOhm"}},
      {"megaohm", {Kind::resistance, 1e6, "MOhm"}},
      {"megaohms", {Kind::resistance, 1e6, "MOhm"}},
      {"us", {Kind::conductance, 1.0, "uS"}},  // "US", "us": micro, never mega
  };
  const std::string folded = lower(exact);
  for (const Spelling& s : words)
    if (folded == s.text) return s.unit;
  return std::nullopt;
}

}  // namespace saferoute::eda
