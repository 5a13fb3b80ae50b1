#include "io/csv.hpp"

#include <istream>
#include <ostream>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "io/file.hpp"

namespace saferoute::io {
namespace {

// One field of a line: a view into the line, or for a quoted field a view of its text
// unquoted, which split_line keeps in a buffer of the caller's (`unquoted`).
struct Field {
  std::string_view text;
  std::size_t unquoted_at = 0, unquoted_size = 0;  // in that buffer, when quoted
  bool quoted = false;
  std::uint32_t column = 0;  // 1-based
  std::string_view value(const std::string& unquoted) const {
    return quoted ? std::string_view(unquoted).substr(unquoted_at, unquoted_size) : text;
  }
};

bool is_blank(char c, char delimiter = ',') {
  return c == ' ' || (c == '\t' && delimiter != '\t');
}

std::string_view trim(std::string_view s, char delimiter = ',') {
  while (!s.empty() && is_blank(s.front(), delimiter)) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back(), delimiter)) s.remove_suffix(1);
  return s;
}

// A line without the '\r' of a CRLF ending.
std::string_view without_cr(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// A line (without_cr) that holds no row: blank, or a '#' comment.
bool holds_no_row(std::string_view line) {
  return trim(line).empty() || line.front() == '#';
}

// The field separator, from the header line: a comma; a tab (TSV, as BIDS writes it) or a
// semicolon (the CSV of locales with a decimal comma) when the header has no comma.
char delimiter_of(std::string_view header) {
  if (header.find(',') != std::string_view::npos) return ',';
  if (header.find('\t') != std::string_view::npos) return '\t';
  if (header.find(';') != std::string_view::npos) return ';';
  return ',';
}

// Splits one line (without its newline) into `fields` (cleared first: the parser reuses one
// vector for every line).
void split_line(std::string_view line, const std::string& source, std::size_t line_no,
                char delimiter, std::vector<Field>& fields, std::string& unquoted) {
  fields.clear();
  std::size_t pos = 0;
  while (true) {
    std::size_t start = pos;
    while (start < line.size() && is_blank(line[start], delimiter)) ++start;
    Field field;
    field.column = static_cast<std::uint32_t>(start + 1);
    if (start < line.size() && line[start] == '"') {
      field.unquoted_at = unquoted.size();
      std::size_t i = start + 1;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            unquoted += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        unquoted += line[i++];
      }
      field.quoted = true;
      field.unquoted_size = unquoted.size() - field.unquoted_at;
      if (!closed) fail_data("unterminated quoted field", {source, line_no, start + 1});
      while (i < line.size() && is_blank(line[i], delimiter)) ++i;
      if (i < line.size() && line[i] != delimiter) {
        fail_data("unexpected character after quoted field", {source, line_no, i + 1});
      }
      pos = i;
    } else {
      const std::size_t comma = line.find(delimiter, pos);
      const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
      field.text = trim(line.substr(pos, end - pos), delimiter);
      pos = end;
    }
    fields.push_back(std::move(field));
    if (pos >= line.size()) break;
    ++pos;                     // skip the comma
    if (pos == line.size()) {  // trailing comma: one more, empty field
      fields.emplace_back();
      fields.back().text = line.substr(pos);  // empty, at the line's end
      fields.back().column = static_cast<std::uint32_t>(pos + 1);
      break;
    }
  }
}

}  // namespace

CsvTable CsvTable::parse(std::string input, std::string source, CsvOptions options) {
  CsvTable table;
  table.text_ = std::move(input);
  const std::string_view text = table.text_;  // not changed from here on
  table.source_ = std::move(source);
  std::size_t line_no = options.first_line - 1;
  const std::size_t first_line = options.first_line;
  std::size_t pos = 0;
  bool have_header = false;
  std::vector<Field> fields;
  // Room for every row at once: the lines counted, the header's fields on each.
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  table.row_line_.reserve(lines);
  const std::size_t first_nul = text.find('\0');  // one search, not one per line
  while (pos < text.size()) {
    std::size_t newline = text.find('\n', pos);
    if (newline == std::string_view::npos) newline = text.size();
    std::string_view line = text.substr(pos, newline - pos);
    pos = newline + 1;
    ++line_no;
    line = without_cr(line);
    if (line_no == first_line && line.substr(0, 3) == "\xEF\xBB\xBF")
      line.remove_prefix(3);  // UTF-8 BOM
    if (first_nul < newline)
      fail_data("binary data (NUL byte) in CSV", {table.source_, line_no, 0});
    if (holds_no_row(line)) continue;
    if (!have_header) {
      table.delimiter_ = delimiter_of(line);
      table.decimal_comma_ = table.delimiter_ == ';';
    }
    split_line(line, table.source_, line_no, table.delimiter_, fields, table.unquoted_);
    if (!have_header) {
      for (const Field& f : fields) {
        const std::string name(f.value(table.unquoted_));
        if (name.empty())
          fail_data("empty column name in header", {table.source_, line_no, f.column});
        if (std::count(table.header_.begin(), table.header_.end(), name) > 0) {
          fail_data("duplicate column '" + name + "' in header",
                    {table.source_, line_no, f.column});
        }
        table.header_.push_back(name);
      }
      table.header_line_ = line_no;
      table.cells_.reserve(lines * table.header_.size());
      have_header = true;
      continue;
    }
    if (fields.size() != table.header_.size()) {
      const std::size_t col = fields.size() > table.header_.size()
                                  ? fields[table.header_.size()].column
                                  : line.size() + 1;
      fail_data("expected " + std::to_string(table.header_.size()) + " fields, found " +
                    std::to_string(fields.size()),
                {table.source_, line_no, col});
    }
    if (options.allow_repeated_header &&
        std::equal(
            fields.begin(), fields.end(), table.header_.begin(),
            [&](const Field& f, const std::string& h) { return f.value(table.unquoted_) == h; })) {
      continue;
    }
    table.row_line_.push_back(line_no);
    for (const Field& f : fields) {
      const std::size_t offset = f.quoted ? text.size() + f.unquoted_at
                                          : static_cast<std::size_t>(f.text.data() - text.data());
      table.cells_.push_back(
          {offset, static_cast<std::uint32_t>(f.value(table.unquoted_).size()), f.column});
    }
  }
  if (!have_header) fail_data("no header row (empty input)", {table.source_});
  return table;
}

CsvTable CsvTable::read(const std::string& path, CsvOptions options) {
  return parse(read_text(path), display_name(path), options);
}

CsvTable CsvTable::of_numbers(const std::vector<std::string>& header,
                              const std::vector<std::vector<double>>& columns, std::string source,
                              CsvOptions options) {
  std::string text;
  for (std::size_t c = 0; c < header.size(); ++c) text += (c == 0 ? "" : ",") + header[c];
  text += '\n';
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  char cell[40];
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const auto [end, ec] = std::to_chars(cell, cell + sizeof cell, columns[c][r]);
      text.append(cell, end).push_back(c + 1 < columns.size() ? ',' : '\n');
    }
  }
  return parse(std::move(text), std::move(source), options);
}

bool CsvTable::has_column(std::string_view name) const {
  return std::find(header_.begin(), header_.end(), name) != header_.end();
}

std::size_t CsvTable::column_index(std::string_view name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) {
    std::string have;
    for (const std::string& h : header_) have += (have.empty() ? "" : ", ") + h;
    fail_data("missing column '" + std::string(name) + "' (columns: " + have + ")",
              header_location());
  }
  return static_cast<std::size_t>(it - header_.begin());
}

std::string_view CsvTable::cell(std::size_t row, std::size_t column) const {
  const Cell& c = cells_.at(row * header_.size() + column);
  if (c.offset >= text_.size())
    return std::string_view(unquoted_).substr(c.offset - text_.size(), c.size);
  return std::string_view(text_).substr(c.offset, c.size);
}

Location CsvTable::location(std::size_t row, std::size_t column) const {
  return {source_, row_line_.at(row), cells_.at(row * header_.size() + column).column};
}

namespace {

// The whole field as a double, a leading '+' allowed (from_chars takes none): std::errc()
// on success, result_out_of_range, or invalid_argument for anything else.
std::errc read_double(std::string_view field, double& value) {
  const char* first = field.data();
  const char* last = first + field.size();
  if (first != last && *first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc()) return ec;
  return end == last ? std::errc() : std::errc::invalid_argument;
}

}  // namespace

double parse_number(std::string_view field, const Location& where, bool allow_non_finite) {
  if (field.empty()) fail_data("empty field where a number is expected", where);
  double value = 0.0;
  const std::errc ec = read_double(field, value);
  if (ec == std::errc::result_out_of_range)
    fail_data("number out of range: '" + std::string(field) + "'", where);
  if (ec != std::errc()) fail_data("not a number: '" + std::string(field) + "'", where);
  if (!allow_non_finite && !std::isfinite(value)) {
    fail_data("non-finite value '" + std::string(field) + "'", where);
  }
  return value;
}

std::vector<double> CsvTable::numbers(std::string_view name, bool allow_non_finite) const {
  const std::size_t col = column_index(name);
  std::vector<double> out(rows());
  std::string text;
  for (std::size_t r = 0; r < rows(); ++r) {
    std::string_view field = cell(r, col);
    if (decimal_comma_) {  // "1,5" is 1.5 there
      text = field;
      std::replace(text.begin(), text.end(), ',', '.');
      field = text;
    }
    // The location (a copy of the source's name) is built only for the message.
    double value = 0.0;
    const bool clean =
        read_double(field, value) == std::errc() && (allow_non_finite || std::isfinite(value));
    out[r] = clean ? value : parse_number(field, location(r, col), allow_non_finite);
  }
  return out;
}

std::vector<double> CsvTable::numbers(std::string_view name, const Range& range) const {
  std::vector<double> out = numbers(name);
  const std::size_t col = column_index(name);
  for (std::size_t r = 0; r < out.size(); ++r)  // the message's strings only for a value outside
    if (!range.contains(out[r])) check_range(range, out[r], std::string(name), location(r, col));
  return out;
}

std::vector<std::string> CsvTable::strings(std::string_view name) const {
  const std::size_t col = column_index(name);
  std::vector<std::string> out(rows());
  for (std::size_t r = 0; r < rows(); ++r) out[r] = std::string(cell(r, col));
  return out;
}

namespace {

__extension__ using Uint128 = unsigned __int128;  // GCC's and Clang's, on 64-bit targets

// |value| = whole + fraction / 10^decimals, the fraction rounded half to even, exactly:
// |value| - floor(|value|) is exact and equals M 2^-s with an integer M < 2^53, so
// M 10^decimals is formed in 128 bits and shifted. Nullopt where that does not fit
// (|value| >= 2^52 or decimals > 17), for the general path.
struct FixedDigits {
  std::uint64_t whole, fraction;
};
constexpr auto kPowersOf10 = [] {
  std::array<std::uint64_t, 18> p{};
  p[0] = 1;
  for (std::size_t i = 1; i < p.size(); ++i) p[i] = p[i - 1] * 10;
  return p;
}();

// Where |value| 10^decimals < 2^51, its nearest integer, half to even, in a few
// operations: p = |value| 10^d rounded, and e = |value| 10^d - p exactly (an FMA's
// residual), |e| <= ulp(p) / 2 <= 1/8. Unless p is halfway between integers, p + e rounds
// as p does (p is a multiple of its ulp, so |p - round(p)| <= 1/2 - ulp(p)); halfway, e
// decides, and an exact tie (e = 0) went to the even one with p.
std::optional<FixedDigits> fixed_digits_fast(double magnitude, int decimals) {
  const std::uint64_t unit = kPowersOf10[static_cast<std::size_t>(decimals)];
  const double scale = static_cast<double>(unit);  // exact: 10^17 < 2^57 has 17 zero bits
  const double p = magnitude * scale;
  if (!(p < 0x1p51)) return std::nullopt;
  const double e = std::fma(magnitude, scale, -p);
  double n = std::nearbyint(p);
  const double off = p - n;  // exact
  if (off == 0.5 && e > 0.0) n += 1.0;
  if (off == -0.5 && e < 0.0) n -= 1.0;
  const auto whole_and_fraction = static_cast<std::uint64_t>(n);
  return FixedDigits{whole_and_fraction / unit, whole_and_fraction % unit};
}

std::optional<FixedDigits> fixed_digits(double value, int decimals) {
  const double magnitude = std::abs(value);
  if (decimals < 0 || decimals > 17 || !(magnitude < 0x1p52)) return std::nullopt;
  if (const auto fast = fixed_digits_fast(magnitude, decimals)) return fast;
  const double floor = std::floor(magnitude);
  const std::uint64_t unit = kPowersOf10[static_cast<std::size_t>(decimals)];
  FixedDigits d{static_cast<std::uint64_t>(floor), 0};
  // fraction = m 2^-shift from its bits (frexp and ldexp are calls: a third of the time).
  const auto bits = std::bit_cast<std::uint64_t>(magnitude - floor);
  const auto biased = static_cast<int>(bits >> 52);
  const std::uint64_t m =
      (bits & ((std::uint64_t{1} << 52) - 1)) | (biased != 0 ? std::uint64_t{1} << 52 : 0);
  const int shift = 1075 - std::max(biased, 1);  // >= 53 for a fraction below 1
  if (m == 0 || shift >= 128) return d;          // below 2^-75: 0 at 17 decimals
  const Uint128 n = Uint128{m} * unit;
  const Uint128 q = n >> shift, rest = n - (q << shift), half = Uint128{1} << (shift - 1);
  // A tie goes to the even last digit: the fraction's, or with no decimals the whole's.
  const bool odd = ((decimals > 0 ? static_cast<std::uint64_t>(q) : d.whole) & 1) != 0;
  d.fraction = static_cast<std::uint64_t>(q) + ((rest > half || (rest == half && odd)) ? 1 : 0);
  if (d.fraction == unit) ++d.whole, d.fraction = 0;
  return d;
}

constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// Fixed-point text of `value` without its trailing zeros, into `buffer` (kFixedBuffer
// bytes: enough for any finite double at up to 17 decimals).
constexpr std::size_t kFixedBuffer = 400;
std::string_view fixed_text(double value, int decimals, char* buffer) {
  if (const auto d = fixed_digits(value, decimals)) {
    auto fraction = d->fraction;
    char* p = buffer;
    if (value < 0 && (d->whole != 0 || fraction != 0)) *p++ = '-';  // "-0" is written "0"
    p = std::to_chars(p, buffer + kFixedBuffer, d->whole).ptr;
    if (decimals > 0) {
      // Every digit of the fraction (its leading zeros too), two at a time from a table,
      // then the trailing zeros cut off the text (cheaper than dividing them off first).
      char* const point = p;
      *p++ = '.';
      for (int i = decimals; i >= 2; i -= 2, fraction /= 100)
        std::memcpy(p + i - 2, &kDigitPairs[2 * (fraction % 100)], 2);
      if (decimals % 2 == 1) p[0] = static_cast<char>('0' + fraction);
      p += decimals;
      while (p[-1] == '0') --p;
      if (p - 1 == point) --p;
    }
    return {buffer, static_cast<std::size_t>(p - buffer)};
  }
  const auto [end, ec] =
      std::to_chars(buffer, buffer + kFixedBuffer, value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) throw std::invalid_argument("format_fixed: decimals");
  std::string_view out(buffer, static_cast<std::size_t>(end - buffer));
  if (out.find('.') != std::string_view::npos) {
    while (out.back() == '0') out.remove_suffix(1);
    if (out.back() == '.') out.remove_suffix(1);
  }
  return out == "-0" ? std::string_view("0") : out;
}

}  // namespace

void append_fixed(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) {
    out += std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    return;
  }
  char buffer[kFixedBuffer];
  out += fixed_text(value, decimals, buffer);
}

std::string format_fixed(double value, int decimals) {
  std::string out;
  append_fixed(out, value, decimals);
  return out;
}

std::string format_general(double value, int significant) {
  char buffer[64];
  const auto [end, ec] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, significant);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

CsvWriter::CsvWriter(std::vector<CsvColumn> columns, bool write_header)
    : columns_(std::move(columns)) {
  if (!write_header) return;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    text_ += (i ? "," : "") + columns_[i].name;
  }
  text_ += '\n';
}

void CsvWriter::drain(std::ostream& out) {
  out.write(text_.data(), static_cast<std::streamsize>(text_.size()));
  text_.clear();
}

void CsvWriter::comment(std::string_view text) {
  if (rows_ > 0 || cell_ > 0) throw std::logic_error("CSV comment after the first row");
  text_.insert(0, "# " + std::string(text) + "\n");
}

void CsvWriter::separator() {
  if (cell_ >= columns_.size()) throw std::logic_error("CSV row has too many cells");
  if (cell_ > 0) text_ += ',';
}

CsvWriter& CsvWriter::add(double value) {
  separator();
  const CsvColumn& column = columns_[cell_];
  if (!std::isfinite(value)) {
    throw Error(ExitCode::software, "refusing to write a non-finite value in column '" +
                                        column.name + "', row " + std::to_string(rows_ + 1));
  }
  if (column.significant > 0) {
    text_ += format_general(value, column.significant);
  } else {
    append_fixed(text_, value, column.decimals);
  }
  ++cell_;
  return *this;
}

CsvWriter& CsvWriter::add(std::string_view text) {
  separator();
  const bool quote = text.find_first_of(",\"") != std::string_view::npos;
  if (!quote) {
    text_ += text;
  } else {
    text_ += '"';
    for (char c : text) text_ += (c == '"') ? std::string("\"\"") : std::string(1, c);
    text_ += '"';
  }
  ++cell_;
  return *this;
}

CsvWriter& CsvWriter::add(std::optional<double> value) {
  return value ? add(*value) : add_empty();
}

CsvWriter& CsvWriter::add_empty() {
  separator();
  ++cell_;
  return *this;
}

CsvWriter& CsvWriter::add(long long value) {
  separator();
  text_ += std::to_string(value);
  ++cell_;
  return *this;
}

void CsvWriter::end_row() {
  if (cell_ != columns_.size()) throw std::logic_error("CSV row has too few cells");
  text_ += '\n';
  cell_ = 0;
  ++rows_;
}

std::string count_of(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

CsvStream::CsvStream(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {
  while (std::getline(in_, header_)) {
    ++line_;
    if (!holds_no_row(without_cr(header_))) break;
  }
  if (holds_no_row(without_cr(header_))) fail_data("no header row", {source_});
  header_table_ = CsvTable::parse(header_ + "\n", source_, {.first_line = line_});
}

std::optional<CsvTable> CsvStream::next() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (holds_no_row(without_cr(line)) || line == header_) continue;
    return CsvTable::parse(header_ + "\n" + line + "\n", source_, {.first_line = line_ - 1});
  }
  if (in_.bad()) throw Error(ExitCode::io, "read failed", {source_});
  return std::nullopt;
}

void CsvStream::answer(std::ostream& out, std::string_view row) const {
  out << row;
  if (!pending()) out.flush();
  if (!out) throw Error(ExitCode::io, "write failed", {"<stdout>"});
}

}  // namespace saferoute::io
