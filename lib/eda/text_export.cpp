#include "eda/text_export.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>
#include <string_view>

#include "eda/units.hpp"
#include "io/error.hpp"
#include "io/log.hpp"

namespace saferoute::eda {
namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// A field without its quotes and the blanks around it.
std::string unquoted(std::string_view field) {
  field = trimmed(field);
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
    field = field.substr(1, field.size() - 2);
  return std::string(trimmed(field));
}

// As io::CsvTable tells it from the header line: a comma, else a tab, else a semicolon.
char delimiter_of(std::string_view line) {
  if (line.find(',') != std::string_view::npos) return ',';
  if (line.find('\t') != std::string_view::npos) return '\t';
  if (line.find(';') != std::string_view::npos) return ';';
  return ',';
}

std::vector<std::string> fields_of(std::string_view line, char delimiter) {
  std::vector<std::string> out;
  std::size_t start = 0;
  bool quoted = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"') quoted = !quoted;
    if (i == line.size() || (line[i] == delimiter && !quoted)) {
      out.push_back(unquoted(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

bool is_number(std::string field, char delimiter) {
  if (delimiter == ';') std::replace(field.begin(), field.end(), ',', '.');
  double v = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  return !field.empty() && ec == std::errc() && end == field.data() + field.size();
}

bool all_numbers(const std::vector<std::string>& fields, char delimiter) {
  return !fields.empty() && std::all_of(fields.begin(), fields.end(), [&](const std::string& f) {
    return is_number(f, delimiter);
  });
}

// The unit a column's name carries: the text in brackets at its end ("GSR (kOhm)",
// "EDA [uS]"), else a suffix after '_' that names a conductance unit ("sc_uS").
std::string unit_in_name(const std::string& name) {
  const std::string t(trimmed(name));
  for (const auto& [open, close] : {std::pair{'(', ')'}, std::pair{'[', ']'}}) {
    const std::size_t at = t.rfind(open);
    if (!t.empty() && t.back() == close && at != std::string::npos)
      return unquoted(std::string_view(t).substr(at + 1, t.size() - at - 2));
  }
  const std::size_t underscore = t.rfind('_');
  if (underscore != std::string::npos && parse_conductance_unit(t.substr(underscore + 1)))
    return t.substr(underscore + 1);
  return {};
}

// A name without a unit in brackets at its end, in lower case, '_' as a space.
std::string plain_name(const std::string& name) {
  std::string t(trimmed(name));
  for (char open : {'(', '['}) {
    const std::size_t at = t.rfind(open);
    if (at != std::string::npos && at > 0) t = std::string(trimmed(t.substr(0, at)));
  }
  std::replace(t.begin(), t.end(), '_', ' ');
  return lower(t);
}

bool says_time(const std::string& name) {
  const std::string p = plain_name(name);
  return p == "time" || p == "time s" || p == "timestamp" || p == "t" || p == "zeit";
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

[[noreturn]] void fail_no_column(const std::string& what, const std::string& wanted,
                                 const std::vector<std::string>& names, const std::string& option,
                                 const io::Location& where) {
  io::fail_data("no " + what + " '" + wanted + "' (columns: " + joined(names) +
                    "; choose one with " + io::option(option) + ", by name or number)",
                where);
}

struct Line {
  std::size_t begin, end;  // in the text, without the newline
};

std::vector<Line> lines_of(const std::string& text) {
  std::vector<Line> out;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    out.push_back({pos, end});
    pos = end + 1;
  }
  return out;
}

bool is_content(std::string_view line) {
  line = trimmed(line);
  return !line.empty() && line.front() != '#';
}

}  // namespace

bool says_skin_conductance(std::string name) {
  const std::string p = plain_name(name);
  return p == "sc" || p.find("eda") != std::string::npos || p.find("gsr") != std::string::npos ||
         p.find("skin conductance") != std::string::npos || p == "conductance";
}

std::optional<std::size_t> column_by_name_or_number(const std::vector<std::string>& names,
                                                    const std::string& wanted) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == wanted) return i;
  std::size_t number = 0;
  const auto [end, ec] = std::from_chars(wanted.data(), wanted.data() + wanted.size(), number);
  if (ec == std::errc() && end == wanted.data() + wanted.size() && number >= 1 &&
      number <= names.size())
    return number - 1;
  return std::nullopt;
}

PreparedText prepare_text_export(std::string text, const TextLayout& layout,
                                 const std::string& source) {
  PreparedText out;
  const std::vector<Line> lines = lines_of(text);
  const auto view = [&](std::size_t k) {
    return std::string_view(text).substr(lines[k].begin, lines[k].end - lines[k].begin);
  };
  std::size_t first = 0;
  while (first < lines.size() && !is_content(view(first))) ++first;
  if (first == lines.size()) {
    out.text = std::move(text);  // empty: io::CsvTable says so
    out.column = layout.column;
    return out;
  }
  const char delimiter = delimiter_of(view(first));
  std::vector<std::string> head = fields_of(view(first), delimiter);
  // A separator after the last field (BioTrace's tab): an empty last name, dropped from
  // every line.
  const bool trailing = head.size() > 1 && head.back().empty();
  if (trailing) head.pop_back();
  const bool header = layout.header && !all_numbers(head, delimiter);
  std::vector<std::string> names = head;
  if (!header) {
    for (std::size_t i = 0; i < names.size(); ++i) names[i] = std::to_string(i + 1);
    if (layout.header) out.notes.push_back("no header row: its columns are numbered from 1");
  }
  const io::Location header_at{source, header ? first + 1 : 1, 0};
  // A row of units under the header: no number in it, numbers in the row after.
  std::optional<std::size_t> units_row;
  std::vector<std::string> units;
  if (header) {
    std::size_t next = first + 1;
    while (next < lines.size() && !is_content(view(next))) ++next;
    std::size_t after = next + 1;
    while (after < lines.size() && !is_content(view(after))) ++after;
    const auto row = [&](std::size_t k) {
      std::vector<std::string> f = fields_of(view(k), delimiter);
      if (trailing && f.size() > 1 && f.back().empty()) f.pop_back();
      return f;
    };
    if (next < lines.size()) {
      units = row(next);
      const bool none_numeric = std::none_of(
          units.begin(), units.end(), [&](const auto& f) { return is_number(f, delimiter); });
      if (none_numeric && after < lines.size() && all_numbers(row(after), delimiter) &&
          std::any_of(units.begin(), units.end(), [](const auto& f) { return !f.empty(); })) {
        units_row = next;
        out.notes.push_back("line " + std::to_string(next + 1) + " is a row of units");
      }
    }
  }
  // The conductance column.
  std::optional<std::size_t> sc;
  if (layout.column_given) {
    sc = column_by_name_or_number(names, layout.column);
    if (!sc) fail_no_column("column", layout.column, names, "column", header_at);
  } else {
    sc = column_by_name_or_number(names, layout.column);
    for (std::size_t i = 0; !sc && i < names.size(); ++i)
      if (header && says_skin_conductance(names[i])) sc = i;
    if (!sc && !header) sc = names.size() >= 2 ? 1 : 0;  // Ledalab's text type 1: time, SC
    if (!sc) {
      io::fail_data("no column '" + layout.column +
                        "' or other saying skin conductance (columns: " + joined(names) +
                        "; choose one with " + io::option("column") + ", by name or number)",
                    header_at);
    }
  }
  // The time column, renamed t_s.
  const bool has_t_s = std::find(names.begin(), names.end(), "t_s") != names.end();
  std::optional<std::size_t> time;
  if (!layout.time_column.empty()) {
    time = column_by_name_or_number(names, layout.time_column);
    if (!time) fail_no_column("time column", layout.time_column, names, "time-column", header_at);
  } else if (!has_t_s && layout.find_time) {
    for (std::size_t i = 0; !time && i < names.size(); ++i)
      if (header && i != *sc && says_time(names[i])) time = i;
    if (!time && !header && !layout.column_given && names.size() >= 2) time = 0;
  }
  if (time && *time == *sc)
    io::fail_data("the time column and the conductance column are the same", header_at);
  if (!header && !layout.column_given && names.size() >= 2 && time == std::optional<std::size_t>{0})
    out.notes.push_back("read as Ledalab's text type 1: time in column 1, conductance in 2");
  if (time && names[*time] != "t_s") {
    out.notes.push_back("'" + names[*time] + "' is the time column");
    names[*time] = "t_s";
  }
  if (!layout.column_given && header && names[*sc] != layout.column)
    out.notes.push_back("'" + names[*sc] + "' is the conductance column");
  out.column = names[*sc];
  if (units_row && *sc < units.size() && !units[*sc].empty()) {
    out.unit = units[*sc];
    if (out.unit.size() >= 2 && (out.unit.front() == '[' || out.unit.front() == '('))
      out.unit = out.unit.substr(1, out.unit.size() - 2);  // "[uS]"
    out.unit_source = "the units row";
  } else if (header) {
    out.unit = unit_in_name(head[*sc]);
    if (!out.unit.empty()) out.unit_source = "the name of column '" + head[*sc] + "'";
  }
  // The strict text: a header of its own (numbered columns first, so that the file's lines
  // keep their numbers), the units row as a comment, no trailing separators.
  std::string strict;
  strict.reserve(text.size() + 64);
  if (!header) {
    std::string row;
    for (const std::string& n : names) row += (row.empty() ? "" : std::string(1, delimiter)) + n;
    strict += row + "\n";
    out.first_line = 0;
  }
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::string_view line = view(k);
    if (header && k == first) {
      std::string row;
      for (const std::string& n : names) {
        const bool quote = n.find(delimiter) != std::string::npos;
        row += (row.empty() ? "" : std::string(1, delimiter)) + (quote ? "\"" + n + "\"" : n);
      }
      strict += row + "\n";
      continue;
    }
    if (units_row && k == *units_row) {
      strict += "#" + std::string(line) + "\n";
      continue;
    }
    if (trailing && k >= first) {
      while (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!line.empty() && line.back() == delimiter) line.remove_suffix(1);
    }
    strict.append(line.data(), line.size());
    strict += '\n';
  }
  out.text = std::move(strict);
  return out;
}

}  // namespace saferoute::eda
