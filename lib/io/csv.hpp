// Strict CSV: a header row, then rows with exactly as many fields. Lines starting with '#'
// are comments (anywhere; typically metadata before the header). Blank lines are skipped.
// Fields may be double-quoted (no embedded newlines); unquoted fields are trimmed of spaces.
// Numbers are parsed with std::from_chars (locale-independent); every error names the
// file, line and column.
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "io/error.hpp"
#include "io/ranges.hpp"

namespace saferoute::io {

struct CsvOptions {
  // Accept a data row equal to the header and skip it (a stream of concatenated files).
  bool allow_repeated_header = false;
  // The line number of the text's first line: a reader that puts a header of its own before
  // a file's data (E4, BIDS physio) keeps the file's own line numbers in messages.
  std::size_t first_line = 1;
};

class CsvTable {
 public:
  // `source` names the input in messages (a path, or "<stdin>"). The separator comes from
  // the header line: a comma; else a tab (TSV), else a semicolon, whose files write
  // numbers with a decimal comma. read(): gzip-compressed files are inflated first.
  // The table keeps `text` and its cells are views into it (a copy of every cell cost a
  // fifth of the parse).
  static CsvTable parse(std::string text, std::string source, CsvOptions options = {});
  // Reads `path` ("-" for stdin) and parses it.
  static CsvTable read(const std::string& path, CsvOptions options = {});
  // The table of samples a reader of a binary format has decoded (columns of equal
  // length under `header`), each cell the shortest text that reads back as the same
  // double, so that every check on a table applies to them unchanged.
  static CsvTable of_numbers(const std::vector<std::string>& header,
                             const std::vector<std::vector<double>>& columns, std::string source,
                             CsvOptions options = {});

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return row_line_.size(); }
  std::size_t line(std::size_t row) const { return row_line_.at(row); }  // 1-based input line
  std::size_t columns() const { return header_.size(); }

  bool has_column(std::string_view name) const;
  // Index of a column; Error(data) naming the header line if there is no such column.
  std::size_t column_index(std::string_view name) const;

  std::string_view cell(std::size_t row, std::size_t column) const;
  // Where a cell starts in the input (file, line, column).
  Location location(std::size_t row, std::size_t column) const;
  Location header_location() const { return {source_, header_line_, 0}; }

  // A whole column as numbers. Rejects empty fields, text and (unless allow_non_finite)
  // NaN and infinities, naming the cell.
  std::vector<double> numbers(std::string_view name, bool allow_non_finite = false) const;
  // A whole column as numbers within `range`, naming the first cell outside it.
  std::vector<double> numbers(std::string_view name, const Range& range) const;
  std::vector<std::string> strings(std::string_view name) const;

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::size_t header_line_ = 0;
  // The input, the text of its quoted cells unquoted, and each cell's place, row-major,
  // rows() * columns(): an offset into the input, or from text_.size() on into unquoted_.
  struct Cell {
    std::size_t offset;
    std::uint32_t size, column;  // column: 1-based character column in its line
  };
  std::string text_, unquoted_;
  std::vector<Cell> cells_;
  std::vector<std::size_t> row_line_;  // 1-based input line of each row
  char delimiter_ = ',';               // ',', or '\t' or ';' (see parse)
  bool decimal_comma_ = false;         // ';'-separated files write 1,5 for 1.5
};

// A CSV input read row by row as its lines arrive (a pipe from a live process): the header
// first, then each data line parsed under it as a one-row table that keeps the line's
// number for messages. '#' comments, blank lines and repeated headers are skipped.
class CsvStream {
 public:
  // Reads up to the header; Error(data) if the input has none.
  CsvStream(std::istream& in, std::string source);
  const CsvTable& header() const { return header_table_; }  // no rows
  // The next data row, or nothing at the end of the input; Error(io) if reading fails.
  std::optional<CsvTable> next();
  // Whether more input is already buffered: a live reader flushes its output when not,
  // i.e. when the next row has yet to arrive (with a file, once per buffer).
  bool pending() const { return in_.rdbuf()->in_avail() > 0; }
  // A live tool's output row for the row just read: written, and flushed unless more
  // input is pending (the reader would wait for it otherwise); Error(io) if writing fails.
  void answer(std::ostream& out, std::string_view row) const;
  std::size_t line() const { return line_; }  // of the row just read

 private:
  std::istream& in_;
  std::string source_, header_;
  std::size_t line_ = 0;
  CsvTable header_table_;
};

// Parses a whole field as a double; Error(data) at `where` if it is not one.
double parse_number(std::string_view field, const Location& where, bool allow_non_finite = false);

// Fixed-point with `decimals` digits, trailing zeros removed ("1.500" -> "1.5", "-0" -> "0").
// Deterministic and locale-independent.
std::string format_fixed(double value, int decimals);
// format_fixed(value, decimals) appended to `out` (the CSV writer's path: no temporary).
void append_fixed(std::string& out, double value, int decimals);

struct CsvColumn {
  std::string name;
  int decimals = 6;     // for numeric cells, fixed point
  int significant = 0;  // if > 0: that many significant digits instead (for p-values)
};

// Shortest general notation with `significant` digits ("1.5e-12", "0.25").
std::string format_general(double value, int significant);
// "1 subject", "2 subjects": a count with its noun, plural by appending "s".
std::string count_of(std::size_t n, const std::string& noun);

// Builds CSV text row by row; write it with write_text().
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<CsvColumn> columns, bool write_header = true);

  // A "# ..." line; only before the first row.
  void comment(std::string_view text);
  // A number; a NaN or an infinity is a bug, not data: Error(software) naming the column.
  CsvWriter& add(double value);
  // A number, or an empty cell for a value that is undefined (R^2 of a constant target).
  CsvWriter& add(std::optional<double> value);
  CsvWriter& add(std::string_view text);
  CsvWriter& add(long long value);
  CsvWriter& add(int value) { return add(static_cast<long long>(value)); }
  // An empty cell, for a value that does not apply.
  CsvWriter& add_empty();
  // Ends the row; throws std::logic_error if it does not have one cell per column.
  void end_row();

  const std::string& text() const& { return text_; }
  // The text moved out (return std::move(writer).text(): no copy of a large table).
  std::string text() && { return std::move(text_); }
  std::size_t rows() const { return rows_; }
  // Writes the text so far to `out` and empties it (its room kept): a long table written as
  // it is made, a block of rows at a time, never whole in memory.
  void drain(std::ostream& out);

 private:
  void separator();
  std::vector<CsvColumn> columns_;
  std::string text_;
  std::size_t cell_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace saferoute::io
