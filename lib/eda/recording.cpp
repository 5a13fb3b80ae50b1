#include "eda/recording.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>

#include "eda/text_export.hpp"
#include "eda/units.hpp"
#include "formats/edf.hpp"
#include "formats/isolated.hpp"
#include "formats/xdf.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/json.hpp"
#include "io/log.hpp"
#include "io/time_axis.hpp"
#include "io/version.hpp"
#include "signal/resample.hpp"

#include <biosig.h>
#include <dlfcn.h>

#include <mutex>

namespace saferoute::eda {
namespace {

constexpr double kFlatLine_uS = 1e-9;  // a range below this is no signal

// Every sample within io::range::skin_conductance (the message says what a value above it
// usually is), and a warning for the samples where an electrode is probably off.
// Most samples below that: not skin conductance in uS, but a unit to state (mS or S).
void check_conductance(const io::CsvTable& table, const std::string& column,
                       const std::vector<double>& sc_uS, const std::string& read_as) {
  const std::size_t col = table.column_index(column);
  const io::Range& range = io::range::skin_conductance;
  std::size_t off = 0, first_off = 0;
  for (std::size_t i = 0; i < sc_uS.size(); ++i) {
    if (sc_uS[i] > range.highest && sc_uS[i] <= 1e8) {  // the size of nS and ADC counts
      io::fail_data("'" + column + "' = " + std::string(table.cell(i, col)) + " is outside the " +
                        range.describe() +
                        " (values in nS, or a resistance in Ohm or kOhm? "
                        "say so with " +
                        io::option("sc-unit") + "; raw ADC counts? the tools expect uS)",
                    table.location(i, col));
    }
    if (!range.contains(sc_uS[i])) io::check_range(range, sc_uS[i], column, table.location(i, col));
    if (sc_uS[i] < io::range::kSkinConductanceOff_uS && off++ == 0) first_off = i;
  }
  if (2 * off > sc_uS.size()) {
    io::fail_data(
        std::to_string(off) + " of " + std::to_string(sc_uS.size()) + " samples, read as " +
            read_as + ", are below " + io::format_general(io::range::kSkinConductanceOff_uS, 3) +
            " uS, the least of skin (values in mS or S? say so with " + io::option("sc-unit") + ")",
        table.location(first_off, col));
  }
  if (off > 0) {
    io::warn(io::format_location(table.location(first_off, col)) + std::to_string(off) +
             " samples below " + io::format_general(io::range::kSkinConductanceOff_uS, 3) +
             " uS (an electrode off?); they are decomposed as they are");
  }
}

// The samples in uS. A resistance must be positive: Error(data) at the first that is not.
void to_conductance(const io::CsvTable& table, const std::string& column,
                    const ConductanceUnit& unit, std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double uS = unit.to_uS(values[i]);
    if (std::isnan(uS)) {
      const std::size_t col = table.column_index(column);
      io::fail_data("'" + column + "' = " + std::string(table.cell(i, col)) +
                        " is not a resistance (in " + unit.name + ", it must be positive)",
                    table.location(i, col));
    }
    values[i] = uS;
  }
}

// Time stamps 0, 1, 2, ... (or from 1): more likely a sample counter than a recording at
// 1 Hz; read as given, with a warning.
void warn_if_sample_index(const io::CsvTable& table, const std::vector<double>& t_s) {
  if (t_s.size() < 3 || (t_s.front() != 0.0 && t_s.front() != 1.0)) return;
  for (std::size_t i = 1; i < t_s.size(); ++i)
    if (t_s[i] - t_s[i - 1] != 1.0) return;
  io::warn(io::format_location(table.location(0, table.column_index("t_s"))) + "t_s counts " +
           io::format_general(t_s[0], 1) + ", " + io::format_general(t_s[1], 1) + ", " +
           io::format_general(t_s[2], 1) +
           ", ...: a sample index? (read as 1 Hz; else give the rate with " + io::option("rate") +
           " and " + io::option("ignore-time") + ")");
}

// The rows a marker column marks (a name or a number; each non-empty cell that is not 0),
// with their labels; none without one.
std::vector<std::pair<std::size_t, std::string>> marked_rows(const io::CsvTable& table,
                                                             const std::string& column) {
  if (column.empty()) return {};
  const std::vector<std::string>& names = table.header();
  const std::optional<std::size_t> col = column_by_name_or_number(names, column);
  if (!col) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    io::fail_data("no marker column '" + column + "' (columns: " + list + "; choose one with " +
                      io::option("events-from") + ")",
                  table.header_location());
  }
  std::vector<std::pair<std::size_t, std::string>> out;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const std::string cell(table.cell(i, *col));
    double v = 1.0;
    const auto [stop, bad] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
    const bool zero = bad == std::errc() && stop == cell.data() + cell.size() && v == 0.0;
    if (!cell.empty() && !zero) out.emplace_back(i, cell);
  }
  return out;
}

// The markers at their rows' times (before any resampling).
void mark(Recording& r, const std::vector<std::pair<std::size_t, std::string>>& rows) {
  for (const auto& [row, label] : rows) r.markers.push_back({r.t_s[row], label});
}

}  // namespace

double rate_of(const std::vector<double>& t_s) {
  const double rate =
      static_cast<double>(t_s.size() - 1) / (t_s.back() - t_s.front());  // the whole span's
  // Time stamps written with a few decimals (k / 100 as 0.01, 0.02, ...) give a rate a few
  // 1e-14 off: the round value it stands for, so that t_s and a given rate give the same result.
  const double round = std::round(rate * 1000.0) / 1000.0;
  return std::abs(rate - round) <= 1e-9 * round ? round : rate;
}

namespace {

// A file's samples as a table, and the start and rate its own header rows state.
struct Loaded {
  io::CsvTable table;
  std::string column;
  std::optional<double> start_s, rate_hz;
  // The unit the file states for the column ("" when it states none) and where it does.
  std::string unit, unit_source;
  std::string format = "csv", channel;  // channel: the label chosen
  std::vector<Marker> markers = {};     // XDF: a marker stream's events
};

// The unit of the samples: the user's (warning where the file states another), else the
// file's, else uS. A unit the file states that is neither conductance nor resistance (an EEG
// channel's uV) is Error(data) unless the user states one.
ConductanceUnit input_unit(const Loaded& l, const ReadOptions& o, const io::Location& where,
                           Recording& r) {
  const bool stated = !states_no_unit(l.unit);
  const std::optional<ConductanceUnit> file =
      stated ? parse_conductance_unit(l.unit) : std::nullopt;
  if (o.sc_unit) {
    if (stated && !(file && *file == *o.sc_unit)) {
      io::warn(io::format_location(where) + l.unit_source + " is '" + l.unit + "'; read as " +
               o.sc_unit->name + ", as " + io::option("sc-unit") + " says");
    }
    r.origin.unit = o.sc_unit->name;
    r.origin.unit_source = "the option";
    return *o.sc_unit;
  }
  if (!stated) return ConductanceUnit{};
  if (!file) {
    io::fail_data(l.unit_source + " is '" + l.unit +
                      "', neither a conductance nor a resistance: not skin conductance (choose "
                      "the channel with " +
                      io::option("column") + ", or state its unit with " + io::option("sc-unit") +
                      ")",
                  where);
  }
  r.origin.unit = file->name;
  r.origin.unit_source = l.unit_source;
  return *file;
}

// The first `count` lines of a text (without their newlines).
std::vector<std::string_view> first_lines(std::string_view text, std::size_t count) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (out.size() < count && pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out.push_back(line);
    pos = end + 1;
  }
  return out;
}

// The number a header row starts with (leading blanks skipped, a comma or blank may end
// it), or nothing when the row is not a number.
std::optional<double> leading_number(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || (end != s.data() + s.size() && *end != ' ' && *end != ','))
    return std::nullopt;
  return v;
}

// E4's two header rows, told apart from a headerless column of values: a Unix start time
// after 2001 and a whole rate from 1 Hz to 10 kHz (E4's own are 4, 32 and 64 Hz).
bool looks_like_e4(std::string_view text) {
  const std::vector<std::string_view> head = first_lines(text, 2);
  if (head.size() < 2) return false;
  const std::optional<double> start = leading_number(head[0]), rate = leading_number(head[1]);
  return start && rate && *start > 1e9 && *rate >= 1.0 && *rate <= 1e4 &&
         *rate == std::round(*rate);
}

// E4: "start\nrate\nvalue\n...": the values under a header of our own, at their lines.
Loaded load_e4(const std::string& text, const std::string& source) {
  const std::vector<std::string_view> head = first_lines(text, 2);
  if (head.size() < 2 || !leading_number(head[0]) || !leading_number(head[1]))
    io::fail_data("not an E4 file: its first two rows must be the start (Unix s) and the rate",
                  {source});
  const std::size_t data = text.find('\n', text.find('\n') + 1) + 1;
  std::string body = "EDA\n" + text.substr(data);
  Loaded l{io::CsvTable::parse(std::move(body), source, {false, 2}),
           "EDA",
           {},
           {},
           "uS",
           "E4's format",
           "e4",
           "EDA"};
  const std::string start(head[0].substr(0, head[0].find(','))),
      rate(head[1].substr(0, head[1].find(',')));
  l.start_s = io::check_range(io::range::time, io::parse_number(start, {source, 1, 1}),
                              "E4 start time", {source, 1, 1});
  l.rate_hz = io::check_range(io::range::eda_rate, io::parse_number(rate, {source, 2, 1}),
                              "E4 rate", {source, 2, 1});
  return l;
}

// The label that is `column`; while no column was named, else the first saying skin
// conductance.
std::optional<std::size_t> choose_label(const std::vector<std::string>& labels,
                                        const std::string& column) {
  auto chosen = std::find(labels.begin(), labels.end(), column);
  if (chosen == labels.end() && column == ReadOptions{}.column)
    chosen = std::find_if(labels.begin(), labels.end(), says_skin_conductance);
  if (chosen == labels.end()) return std::nullopt;
  return static_cast<std::size_t>(chosen - labels.begin());
}

[[noreturn]] void fail_no_label(const std::string& what, const std::string& column,
                                const std::vector<std::string>& labels, const io::Location& where) {
  std::string listed;
  for (const std::string& label : labels) listed += (listed.empty() ? "" : ", ") + label;
  io::fail_data("no " + what + " '" + column + "' (" + what + "s: " + listed +
                    "; choose one with " + io::option("column") + ")",
                where);
}

bool is_bids(const std::string& path, const ReadOptions& o) {
  return o.format == RecordingFormat::bids ||
         (o.format == RecordingFormat::automatic && path != "-" &&
          (path.ends_with("_physio.tsv") || path.ends_with("_physio.tsv.gz")));
}

// X_physio.tsv[.gz] -> X_physio.json.
std::string bids_sidecar(const std::string& path) {
  const std::size_t extension = path.ends_with(".gz") ? 7 : 4;
  return path.substr(0, path.size() - std::min(path.size(), extension)) + ".json";
}

// The unit a BIDS sidecar states for column `chosen`: the column's own description
// ({"EDA": {"Units": "uS"}}, as BIDS describes tabular columns), else a top-level "Units",
// one name for every column or a list beside "Columns".
std::pair<std::string, std::string> bids_unit(const io::Json& meta, const io::JsonReader& r,
                                              const std::vector<std::string>& names,
                                              std::size_t chosen) {
  const std::string& column = names[chosen];
  if (meta.contains(column) && meta[column].is_object() && meta[column].contains("Units")) {
    const std::string pointer = "/" + column + "/Units";
    if (!meta[column]["Units"].is_string()) r.fail(pointer, "must be a unit's name");
    return {meta[column]["Units"].get<std::string>(), "the sidecar's " + pointer};
  }
  if (!meta.contains("Units")) return {};
  const io::Json& units = meta["Units"];
  if (units.is_string()) return {units.get<std::string>(), "the sidecar's /Units"};
  if (!units.is_array() || units.size() != names.size())
    r.fail("/Units", "must be a unit's name, or one per entry of /Columns");
  const std::string pointer = "/Units/" + std::to_string(chosen);
  if (!units[chosen].is_string()) r.fail(pointer, "must be a unit's name");
  return {units[chosen].get<std::string>(), "the sidecar's " + pointer};
}

// BIDS physio: the sidecar names the columns and states the rate and start.
Loaded load_bids(const std::string& path, const std::string& text, const ReadOptions& o) {
  const std::string sidecar = bids_sidecar(path);
  const io::Json meta = io::read_json(sidecar);
  const io::JsonReader r{io::display_name(sidecar)};
  const double rate =
      r.number(r.member(meta, "SamplingFrequency", ""), "/SamplingFrequency", io::range::eda_rate);
  const double start =
      meta.contains("StartTime") ? r.number(meta["StartTime"], "/StartTime", io::range::time) : 0.0;
  const io::Json& columns = r.member(meta, "Columns", "");
  if (!columns.is_array() || columns.empty()) r.fail("/Columns", "must list the columns");
  std::vector<std::string> names;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (!columns[i].is_string()) r.fail("/Columns/" + std::to_string(i), "must be a name");
    names.push_back(columns[i].get<std::string>());
  }
  const auto chosen = choose_label(names, o.column);
  if (!chosen) fail_no_label("column", o.column, names, {io::display_name(path)});
  std::string header;
  for (const std::string& name : names) header += (header.empty() ? "" : "\t") + name;
  const auto [unit, where] = bids_unit(meta, r, names, *chosen);
  return {io::CsvTable::parse(header + "\n" + text, io::display_name(path), {false, 0}),
          names[*chosen],
          start,
          rate,
          unit,
          where,
          "bids",
          names[*chosen]};
}

// EDF, BDF, GDF, AcqKnowledge and the other formats libbiosig reads: the channel whose
// label is the options' column (else the first saying skin conductance), in
// physical units, at its own rate, from the recording's start (t = 0). Its samples go
// into the table (CsvTable::of_numbers), line k + 1 holding sample k.
// libbiosig keeps global state (two EDF files read at once corrupt the heap): one reader at
// a time, for a folder run's threads.
std::mutex& library_reader() {
  static std::mutex m;
  return m;
}

// libbiosig's functions, from the library opened on first use (see CMakeLists.txt: linked,
// it cost every run of a tool 3 ms of dynamic linking, reading EDF or not).
struct Biosig {
  decltype(&::sopen) open;
  decltype(&::sread) read;
  decltype(&::sclose) close;
  decltype(&::destructHDR) destruct;
  decltype(&::serror2) error;
  decltype(&::biosig_get_number_of_channels) channel_count;
  decltype(&::biosig_get_channel) channel;
  decltype(&::biosig_channel_get_physdim) unit;
};

// The library's functions; Error(software) at `where` if it is not installed.
const Biosig& biosig(const io::Location& where = {}) {
  static const Biosig functions = [&] {
    void* library = dlopen(SAFEROUTE_BIOSIG_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      throw io::Error(
          io::ExitCode::software,
          std::string("cannot load libbiosig (") + dlerror() + "): install Debian's libbiosig3",
          where);
    }
    const auto symbol = [&]<class F>(F& f, const char* name) {
      f = reinterpret_cast<F>(dlsym(library, name));
      if (f == nullptr)
        throw io::Error(io::ExitCode::software, std::string("libbiosig has no ") + name, where);
    };
    Biosig b{};
    symbol(b.open, "sopen");
    symbol(b.read, "sread");
    symbol(b.close, "sclose");
    symbol(b.destruct, "destructHDR");
    symbol(b.error, "serror2");
    symbol(b.channel_count, "biosig_get_number_of_channels");
    symbol(b.channel, "biosig_get_channel");
    symbol(b.unit, "biosig_channel_get_physdim");
    return b;
  }();
  return functions;
}

// An EDF or BDF file (by its name, or by its content: libbiosig goes by the content) has
// its header checked by our own reader first; libbiosig crashed on damaged ones.
void check_edf_like(const std::string& path) {
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string start(8, '\0');
  std::ifstream(path, std::ios::binary).read(start.data(), 8);
  if (lower.ends_with(".edf") || lower.ends_with(".bdf") || formats::looks_like_edf(start))
    formats::read_edf_header(path);
}

// The chosen channel of a file libbiosig reads (in the reading child): the rate, then the
// values in uS.
std::string read_biosig_channel(const Biosig& lib, const std::string& path, const ReadOptions& o,
                                const std::string& source) {
  HDRTYPE* hdr = lib.open(path.c_str(), "r", nullptr);
  struct Closer {
    HDRTYPE* h;
    ~Closer() {
      if (h != nullptr) {
        biosig().close(h);
        biosig().destruct(h);
      }
    }
  } closer{hdr};
  if (hdr == nullptr || lib.error(hdr) != 0) {
    io::fail_data(std::string("not a recording libbiosig can read") +
                      (hdr != nullptr && hdr->AS.B4C_ERRMSG != nullptr
                           ? std::string(": ") + hdr->AS.B4C_ERRMSG
                           : ""),
                  {source});
  }
  const long channels = lib.channel_count(hdr);
  std::vector<std::string> labels;
  for (long k = 0; k < channels; ++k)
    labels.emplace_back(lib.channel(hdr, static_cast<int>(k))->Label);
  const auto found = choose_label(labels, o.column);
  if (!found) fail_no_label("channel", o.column, labels, {source});
  const auto chosen = static_cast<long>(*found);
  CHANNEL_TYPE* channel = lib.channel(hdr, static_cast<int>(chosen));
  for (long k = 0; k < channels; ++k) hdr->CHANNEL[k].OnOff = k == chosen ? 1 : 0;
  const char* unit = lib.unit(channel);
  if (channel->SPR == 0 || hdr->SPR % channel->SPR != 0)
    io::fail_data("channel '" + std::string(channel->Label) + "' is not sampled regularly",
                  {source});
  const double rate = hdr->SampleRate * channel->SPR / hdr->SPR;
  const std::size_t step = hdr->SPR / channel->SPR;  // biosig repeats a slower channel's samples
  if (hdr->NRec <= 0) io::fail_data("no data records", {source});
  const std::size_t read = lib.read(nullptr, 0, static_cast<std::size_t>(hdr->NRec), hdr);
  if (lib.error(hdr) != 0 || read == 0) io::fail_data("cannot read its data", {source});
  const std::size_t rows = hdr->data.size[0];
  io::check_sample_count(static_cast<double>(rows / step), "the recording", {source});
  std::vector<double> values;
  for (std::size_t i = 0; i < rows; i += step) values.push_back(hdr->data.block[i]);
  return formats::Packer()
      .number(rate)
      .text(channel->Label)
      .text(unit != nullptr ? unit : "")
      .numbers(values)
      .release();
}

// EDF, BDF, GDF, AcqKnowledge by libbiosig, in a child process (formats::run_isolated):
// libbiosig has crashed on damaged files.
Loaded load_biosig(const std::string& path, const ReadOptions& o) {
  const std::lock_guard<std::mutex> one_at_a_time(library_reader());
  const std::string source = io::display_name(path);
  if (!io::file_exists(path)) throw io::Error(io::ExitCode::no_input, "no such file", {source});
  check_edf_like(path);
  const Biosig& lib = biosig({source});  // loaded here: no dlopen in the child
  const std::string bytes = formats::run_isolated(
      [&] { return read_biosig_channel(lib, path, o, source); }, source, "libbiosig");
  formats::Unpacker reply(bytes);
  const double rate = reply.number();
  std::string label = reply.text();
  std::string unit = reply.text();
  return {io::CsvTable::of_numbers({"EDA"}, {reply.numbers()}, source, {false, 0}),
          "EDA",
          0.0,
          rate,
          std::move(unit),
          "the channel's physical dimension",
          "biosig",
          std::move(label)};
}

// XDF (formats::read_xdf): the stream named or typed as `stream` says, else the first saying skin
// conductance; its channel by label.
// A stream whose type names another signal (LSL's types: EEG, ECG, EMG, EOG, Audio, Gaze,
// Mocap, Markers, ...) and that states no conductance unit is not skin conductance, even
// when chosen by name: Error(data) naming its type, unless the user states the unit.
void check_stream_type(const formats::XdfStream& stream, const std::string& unit,
                       const ReadOptions& o, const std::string& source) {
  if (o.sc_unit || says_skin_conductance(stream.type) || parse_conductance_unit(unit)) return;
  std::string type = stream.type;
  std::transform(type.begin(), type.end(), type.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  for (const char* other : {"EEG", "ECG", "EKG", "EMG", "EOG", "MEG", "NIRS", "AUDIO", "GAZE",
                            "MOCAP", "MARKERS", "VIDEO", "ACCELEROMETER", "PPG"}) {
    if (type == other) {
      io::fail_data("stream '" + stream.name + "' is of type '" + stream.type + "'" +
                        (unit.empty() ? "" : " in '" + unit + "'") +
                        ", not skin conductance (choose another with " + io::option("stream") +
                        ", or state its unit with " + io::option("sc-unit") + ")",
                    {source});
    }
  }
}

Loaded load_xdf(const std::string& path, const ReadOptions& o) {
  const std::string source = io::display_name(path);
  const std::vector<formats::XdfStream> streams = formats::read_xdf(path);
  const formats::XdfStream* stream =
      formats::find_stream(streams, o.stream, [](const formats::XdfStream& s) {
        return says_skin_conductance(s.name) || says_skin_conductance(s.type);
      });
  if (stream == nullptr) {
    io::fail_data(
        "no stream " +
            (o.stream.empty() ? std::string("saying skin conductance") : "'" + o.stream + "'") +
            " (streams: " + formats::describe_streams(streams) + "; choose one with " +
            io::option("stream") + ")",
        {source});
  }
  if (!(stream->nominal_rate_hz > 0.0))
    io::fail_data("stream '" + stream->name + "' has no nominal rate", {source});
  const auto found = choose_label(stream->labels, o.column);
  if (!found && o.column != ReadOptions{}.column)
    io::fail_data("stream '" + stream->name + "' has no channel '" + o.column + "'", {source});
  const std::size_t channel = found.value_or(0);  // an unlabelled stream's first channel
  const std::string unit = channel < stream->units.size() ? stream->units[channel] : "";
  check_stream_type(*stream, unit, o, source);
  const double start = stream->time_s.empty() ? 0.0 : stream->time_s.front();
  std::vector<Marker> markers;
  if (!o.events_column.empty()) {
    const auto marker = std::find_if(streams.begin(), streams.end(), [&](const auto& s) {
      return s.name == o.events_column || s.type == o.events_column;
    });
    if (marker == streams.end()) {
      io::fail_data("no marker stream '" + o.events_column +
                        "' (streams: " + formats::describe_streams(streams) + "; choose one with " +
                        io::option("events-from") + ")",
                    {source});
    }
    for (const auto& [time_s, label] : marker->events) markers.push_back({time_s, label});
  }
  return {
      io::CsvTable::of_numbers({"EDA"}, {stream->channels[channel]}, source, {false, 0}),
      "EDA",
      start,
      stream->nominal_rate_hz,
      unit,
      "the unit of stream '" + stream->name + "' (type '" + stream->type + "')",
      "xdf",
      stream->name + "/" +
          (stream->labels[channel].empty() ? std::to_string(channel + 1) : stream->labels[channel]),
      std::move(markers)};
}

// BioTrace+ / NeXus raw exports, by their first line (English or German).
bool looks_like_biotrace(std::string_view text) {
  const std::vector<std::string_view> head = first_lines(text, 1);
  return !head.empty() && (head[0].starts_with("RAW Data export file (tab separated)") ||
                           head[0].starts_with("Unbearbeiteter Daten-Export (tab separat)"));
}

// A BioTrace raw export as strict CSV: its metadata lines, the two after the labels and the
// footer made comments (the file's lines keep their numbers), the labels the header, the
// rate from "Output rate:" (German "Ausgabegeschwindigkeit:").
Loaded load_biotrace(const std::string& text, const ReadOptions& o, const std::string& source) {
  constexpr std::size_t kLabelsLine = 12, kFirstDataLine = 15;
  const std::vector<std::string_view> lines = first_lines(text, text.size());
  if (lines.size() < kFirstDataLine)
    io::fail_data("a BioTrace export has its samples from line 15: this one has " +
                      std::to_string(lines.size()) + " lines",
                  {source});
  std::optional<double> rate;
  std::size_t rate_line = 0;
  for (std::size_t k = 0; k < kLabelsLine - 1 && !rate; ++k) {
    for (const char* key : {"Output rate:", "Ausgabegeschwindigkeit:"}) {
      if (!lines[k].starts_with(key)) continue;
      const std::string_view value =
          lines[k].substr(lines[k].find_first_not_of(" \t", std::strlen(key)));
      rate = io::parse_number(value.substr(0, value.find_first_of(" \t")),
                              {source, k + 1, std::strlen(key) + 1});
      rate_line = k + 1;
    }
  }
  if (!rate) io::fail_data("a BioTrace export without an \"Output rate:\" line", {source});
  io::check_range(io::range::eda_rate, *rate, "BioTrace output rate", {source, rate_line, 1});
  // The footer: the lines after the last that starts with a number.
  std::size_t last = lines.size();
  while (last > kFirstDataLine &&
         !leading_number(lines[last - 1].substr(0, lines[last - 1].find('\t'))))
    --last;
  std::string strict;
  strict.reserve(text.size() + 64);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    std::string_view line = lines[k];
    const bool data = k + 1 >= kFirstDataLine && k < last;
    if (k + 1 == kLabelsLine || data) {
      if (!line.empty() && line.back() == '\t') line.remove_suffix(1);  // its trailing tab
    } else {
      strict += '#';
    }
    strict += line;
    strict += '\n';
  }
  io::CsvTable table = io::CsvTable::parse(std::move(strict), source);
  const auto chosen = choose_label(table.header(), o.column);
  if (!chosen) fail_no_label("column", o.column, table.header(), {source, kLabelsLine, 0});
  std::string column = table.header()[*chosen];
  return {std::move(table), column, 0.0, rate, {}, {}, "biotrace", column};
}

// A delimited text export (eda/text_export.hpp) as strict CSV.
Loaded load_text(std::string text, const ReadOptions& o, const std::string& source) {
  TextLayout layout;
  layout.header = !o.no_header;
  layout.column = o.column;
  layout.column_given = o.column != ReadOptions{}.column;
  layout.time_column = o.time_column;
  layout.find_time = !(o.rate_hz > 0.0);
  PreparedText p = prepare_text_export(std::move(text), layout, source);
  for (const std::string& note : p.notes) io::info(source + ": " + note);
  return {io::CsvTable::parse(std::move(p.text), source, {false, p.first_line}),
          p.column,
          {},
          {},
          std::move(p.unit),
          std::move(p.unit_source),
          "csv",
          p.column};
}

Loaded load(const std::string& path, const ReadOptions& o) {
  RecordingFormat format = o.format;
  for (const char* extension : {".edf", ".bdf", ".gdf", ".acq", ".EDF", ".BDF", ".GDF", ".ACQ"})
    if (format == RecordingFormat::automatic && path.ends_with(extension))
      format = RecordingFormat::biosig;
  if (format == RecordingFormat::automatic && path.ends_with(".xdf")) format = RecordingFormat::xdf;
  if (format == RecordingFormat::biosig) return load_biosig(path, o);
  if (format == RecordingFormat::xdf) return load_xdf(path, o);
  if (format == RecordingFormat::automatic && is_bids(path, o)) format = RecordingFormat::bids;
  std::string text = io::read_text(path);
  if (format == RecordingFormat::automatic) {
    format = looks_like_biotrace(text) ? RecordingFormat::biotrace
             : looks_like_e4(text)     ? RecordingFormat::e4
                                       : RecordingFormat::csv;
  }
  if (format == RecordingFormat::e4) return load_e4(text, io::display_name(path));
  if (format == RecordingFormat::biotrace) return load_biotrace(text, o, io::display_name(path));
  if (format == RecordingFormat::bids) {
    if (path == "-")
      io::fail_usage("a BIDS recording is read from its file (its sidecar is beside it)");
    return load_bids(path, text, o);
  }
  return load_text(std::move(text), o, io::display_name(path));
}

// Onto the grid t0 + k / rate by linear interpolation; split into segments, each on its
// own grid, at every step longer than the gap allowed (interpolating over it would invent
// the data).
Recording resampled(const Recording& r, const ReadOptions& o) {
  const double rate =
      io::check_range(io::range::eda_rate, o.resample_hz, io::option("resample") + " rate");
  std::vector<std::size_t> cuts{0};
  for (std::size_t i = 1; i < r.t_s.size(); ++i)
    if (r.t_s[i] - r.t_s[i - 1] > o.max_gap_s) cuts.push_back(i);
  cuts.push_back(r.t_s.size());
  Recording out;
  out.origin = r.origin;
  out.markers = r.markers;
  out.rate_hz = rate;
  out.segment_starts.clear();
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const std::vector<double> t(r.t_s.begin() + cuts[k], r.t_s.begin() + cuts[k + 1]);
    const std::vector<double> sc(r.sc_uS.begin() + cuts[k], r.sc_uS.begin() + cuts[k + 1]);
    std::vector<double> grid;
    for (std::size_t j = 0; t.front() + static_cast<double>(j) / rate <= t.back(); ++j)
      grid.push_back(t.front() + static_cast<double>(j) / rate);
    io::check_sample_count(static_cast<double>(out.t_s.size() + grid.size()),
                           "the resampled recording");
    const std::vector<double> values = signal::interpolate_linear(t, sc, grid);
    out.segment_starts.push_back(out.t_s.size());
    out.t_s.insert(out.t_s.end(), grid.begin(), grid.end());
    out.sc_uS.insert(out.sc_uS.end(), values.begin(), values.end());
  }
  if (out.segment_starts.size() > 1)
    io::info("split into " + std::to_string(out.segment_starts.size()) +
             " segments at the gaps longer than " + io::option("max-gap") + " " +
             io::format_general(o.max_gap_s, 4) + " s");
  return out;
}

}  // namespace

std::vector<std::string> files_read(const std::string& path, const ReadOptions& o) {
  if (is_bids(path, o)) return {path, bids_sidecar(path)};
  return {path};
}

Recording read_recording(const std::string& path, const ReadOptions& o) {
  const Loaded loaded = load(path, o);
  const io::CsvTable& table = loaded.table;
  const std::string& column = loaded.column;
  if (!table.has_column(column)) {
    io::fail_data("no column '" + column + "' (choose one with " + io::option("column") + ")",
                  table.header_location());
  }
  io::SampleClock clock;
  if (o.rate_hz > 0.0) clock.rate_hz = o.rate_hz;
  clock.seconds_per_unit = o.seconds_per_time_unit;
  clock.rates = io::range::eda_rate;
  clock.offers_replace_time = true;
  clock.replace_time = o.ignore_time;
  Recording r;
  // Sorted and without repeats, as every experiment file (then uniform, as CDA needs).
  if (!loaded.rate_hz) r.t_s = io::read_sample_times(table, clock).t_s;
  if (loaded.rate_hz && o.ignore_time && !clock.rate_hz)
    io::fail_usage(io::option("ignore-time") + " needs " + io::option("rate"));
  r.origin.file = io::display_name(path);
  r.origin.format = loaded.format;
  r.origin.channel = loaded.channel;
  const ConductanceUnit unit = input_unit(loaded, o, table.header_location(), r);
  r.sc_uS = table.numbers(column);
  if (r.sc_uS.size() < 3) io::fail_data("fewer than 3 samples", table.header_location());
  to_conductance(table, column, unit, r.sc_uS);
  check_conductance(table, column, r.sc_uS, r.origin.unit + " (" + r.origin.unit_source + ")");
  // A marker column of the table; XDF's markers are a stream's, on the recording's clock.
  const auto marked = loaded.format == "xdf" ? std::vector<std::pair<std::size_t, std::string>>{}
                                             : marked_rows(table, o.events_column);
  r.markers = loaded.markers;
  const auto [lowest, highest] = std::minmax_element(r.sc_uS.begin(), r.sc_uS.end());
  if (*highest - *lowest < kFlatLine_uS) {
    io::fail_data("the conductance is a flat line (range " +
                      io::format_general(*highest - *lowest, 3) + " uS): nothing to decompose",
                  table.header_location());
  }
  if (loaded.rate_hz) {  // the file states its own rate and start
    if (o.rate_hz > 0.0 && !o.ignore_time)
      io::fail_usage(io::display_name(path) + " states its own rate: " + io::option("rate") +
                     " is for files without one");
    r.rate_hz = o.rate_hz > 0.0 ? o.rate_hz : *loaded.rate_hz;
    for (std::size_t i = 0; i < r.sc_uS.size(); ++i)
      r.t_s.push_back(*loaded.start_s + static_cast<double>(i) / r.rate_hz);
    mark(r, marked);
    return r;
  }
  mark(r, marked);
  if (clock.rate_hz) {
    r.rate_hz = *clock.rate_hz;
    return r;
  }
  if (o.resample_hz > 0.0) return resampled(r, o);
  warn_if_sample_index(table, r.t_s);
  const double step = signal::median_step(r.t_s);
  for (std::size_t i = 1; i < r.t_s.size(); ++i) {
    const double here = r.t_s[i] - r.t_s[i - 1];
    if (std::abs(here - step) > 0.01 * step) {
      io::fail_data("t_s is not uniform: step " + io::format_general(here, 6) + " s, expected " +
                        io::format_general(step, 6) + " s (a gap or a jitter over 1%: " +
                        io::option("resample") + " HZ brings them onto a grid)",
                    table.location(i, table.column_index("t_s")));
    }
  }
  const double implied = rate_of(r.t_s);
  if (!(implied >= kPlausibleRateLow_Hz && implied <= kPlausibleRateHigh_Hz)) {
    io::fail_data("t_s implies a sampling rate of " + io::format_general(implied, 4) +
                      " Hz, outside the 1 Hz to 100 kHz of skin conductance: are the time stamps "
                      "in ms or us? (say so with " +
                      io::option("time-unit") + " ms or us)",
                  table.location(1, table.column_index("t_s")));
  }
  r.rate_hz = implied;
  return r;
}

std::vector<Recording> segments(const Recording& r) {
  std::vector<Recording> out;
  for (std::size_t k = 0; k < r.segment_starts.size(); ++k) {
    const auto from = static_cast<std::ptrdiff_t>(r.segment_starts[k]);
    const auto to = static_cast<std::ptrdiff_t>(
        k + 1 < r.segment_starts.size() ? r.segment_starts[k + 1] : r.t_s.size());
    out.push_back({{r.t_s.begin() + from, r.t_s.begin() + to},
                   {r.sc_uS.begin() + from, r.sc_uS.begin() + to},
                   r.rate_hz,
                   {0},
                   r.origin,
                   r.markers});
  }
  return out;
}

void write_decomposition_csv(std::ostream& out, const Recording& r, const Decomposition& d) {
  constexpr std::size_t kBlockRows = 4096;
  io::CsvWriter w({{"t_s", 6}, {"sc_uS", 6}, {"tonic_uS", 6}, {"phasic_uS", 6}, {"driver", 6}});
  for (std::size_t i = 0; i < r.sc_uS.size(); ++i) {
    w.add(r.t_s[i]).add(r.sc_uS[i]).add(d.tonic_uS[i]).add(d.phasic_uS[i]).add(d.driver[i]);
    w.end_row();
    if (w.rows() % kBlockRows == 0) w.drain(out);
  }
  w.drain(out);
}

io::Json report_json(const std::string& method, const Recording& r, const Decomposition& d,
                     const io::Json& options, const std::vector<SegmentReport>& segments,
                     const std::vector<std::string>& warnings) {
  io::Json scrs = io::Json::array();
  for (const Scr& s : d.scrs) {
    scrs.push_back({{"onset_s", r.t_s.front() + s.onset_s},
                    {"peak_s", r.t_s.front() + s.peak_s},
                    {"amplitude_uS", s.amplitude_uS}});
  }
  io::Json out = {{"format", "saferoute-eda-report"},
                  {"format_version", 1},
                  {"generator", std::string("eda-preprocess ") + kVersion},
                  {"method", method},
                  {"rate_hz", r.rate_hz},
                  {"samples", r.sc_uS.size()},
                  {"tau1_s", d.tau1_s},
                  {"tau2_s", d.tau2_s},
                  {"scrs", scrs},
                  {"input_unit", {{"unit", r.origin.unit}, {"source", r.origin.unit_source}}},
                  {"recording",
                   {{"file", r.origin.file},
                    {"format", r.origin.format},
                    {"channel", r.origin.channel},
                    {"start_s", r.t_s.front()},
                    {"duration_s", r.t_s.back() - r.t_s.front()}}},
                  {"warnings", warnings},
                  {"options", options}};
  if (method == "cda") {
    out["criteria"] = {{"indistinctness", d.criteria.indistinctness},
                       {"negativity", d.criteria.negativity},
                       {"compound", d.criteria.compound()}};
    if (d.ledalab) {
      out["ledalab_criterion"] = {{"discreteness", d.ledalab->discreteness},
                                  {"negativity", d.ledalab->negativity},
                                  {"compound", d.ledalab->compound()},
                                  {"decimated_compound", d.ledalab->decimated_compound},
                                  {"decimated_rate_hz", d.ledalab->analysis_rate_hz},
                                  {"full_rate", d.ledalab->full_rate}};
    }
    out["evaluations"] = d.evaluations;
  }
  if (method == "cvx")
    out["qp"] = {{"objective", d.qp_objective}, {"iterations", d.solver_iterations}};
  if (!segments.empty()) {
    io::Json list = io::Json::array();
    for (const SegmentReport& g : segments) {
      list.push_back({{"start_s", g.start_s},
                      {"end_s", g.end_s},
                      {"samples", g.samples},
                      {"tau1_s", g.tau1_s},
                      {"tau2_s", g.tau2_s},
                      {"scr_count", g.scr_count}});
    }
    out["segments"] = list;
  }
  return out;
}

}  // namespace saferoute::eda
