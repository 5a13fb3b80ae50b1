// Delimited text exports of skin conductance as lab software writes them, made into the
// strict CSV that io::CsvTable reads: without a header row (Ledalab's text types), with a
// row of units under the header (BioTrace, AcqKnowledge's text export), with a separator
// after the last field, with the columns chosen by name or number and the conductance and
// time columns found by their names when none is given.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace saferoute::eda {

struct TextLayout {
  bool header = true;  // false: the first line is data; the columns are named 1, 2, ...
  // The conductance column: a name, else a number (1 is the first); the default looks for
  // sc_uS, then a name saying skin conductance.
  std::string column = "sc_uS";
  bool column_given = false;
  // The time column, renamed t_s: a name or a number; empty: t_s, else a column named time
  // (time, time_s, "Time [s]", timestamp; any case) when `find_time` holds.
  std::string time_column;
  bool find_time = true;
};

struct PreparedText {
  std::string text;                // a header row (t_s for the time column), then the data
  std::size_t first_line = 1;      // the line number of text's first line (0: a header added)
  std::string column;              // the conductance column's name in `text`
  std::string unit;                // the conductance's unit in a units row or its name, or ""
  std::string unit_source;         // "the units row" or "the column's name"
  std::vector<std::string> notes;  // how the layout was read, for the log
};

// Whether a column's name says skin conductance: SC, or holding EDA or GSR, or "skin
// conductance" (any case, '_' as a space, a unit in brackets ignored).
bool says_skin_conductance(std::string name);

// The column that `wanted` names among `names`: by name, else by number (1 is the first).
std::optional<std::size_t> column_by_name_or_number(const std::vector<std::string>& names,
                                                    const std::string& wanted);

// Error(data) naming `source` and the columns there are when the conductance or the time
// column is not found.
PreparedText prepare_text_export(std::string text, const TextLayout& layout,
                                 const std::string& source);

}  // namespace saferoute::eda
