// Skin-conductance recordings in and decompositions out: the CSV formats of eda-preprocess
// and its report (schemas/eda-report.schema.json).
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "eda/units.hpp"
#include "io/json.hpp"

namespace saferoute::eda {

// Where a recording's samples came from, for the report and messages.
struct RecordingOrigin {
  std::string file;     // as messages name it ("stdin" for -)
  std::string format;   // csv, e4, bids, biosig, xdf
  std::string channel;  // the column, the channel's label, or XDF's "stream/channel"
  // The unit the samples were read in (converted to uS) and what said so: the file
  // ("the channel's physical dimension", "the sidecar's /EDA/Units", ...), "the option",
  // or "assumed" when nothing did.
  std::string unit = "uS", unit_source = "assumed";
};

// An event a recording marks itself: a marker column's non-empty, non-zero cell.
struct Marker {
  double t_s;
  std::string label;
};

struct Recording {
  std::vector<double> t_s, sc_uS;
  double rate_hz = 0.0;
  // The first sample of each segment, ascending from 0: resampling (resample_hz) splits a recording
  // at the gaps longer than max_gap_s, and each segment has its own grid t0 + k / rate_hz.
  std::vector<std::size_t> segment_starts{0};
  RecordingOrigin origin;
  std::vector<Marker> markers;  // with ReadOptions::events_column
};

// The segments of a recording, each a recording of its own.
std::vector<Recording> segments(const Recording& r);

// One segment's span and its own decomposition's figures, for the report.
struct SegmentReport {
  double start_s = 0.0, end_s = 0.0;  // t_s of its first and last samples
  std::size_t samples = 0;
  double tau1_s = 0.0, tau2_s = 0.0;
  std::size_t scr_count = 0;
};

// The sampling rate of uniform time stamps: from their whole span, and the nearest
// multiple of 0.001 Hz when within 1e-9 of it (relative).
double rate_of(const std::vector<double>& t_s);

// How to read a recording where labs differ: the column, the units of time and of
// conductance, and a rate for files without time stamps.
// CSV (or TSV, ';', gzip: io::CsvTable); an Empatica E4 EDA.csv (its first row the start
// in Unix s, its second the rate, then one value per row, no header); a BIDS physiological
// recording (*_physio.tsv[.gz], no header row, with its *_physio.json sidecar giving
// SamplingFrequency, StartTime and Columns). automatic: BIDS by the name, E4 by its two
// numeric first rows, else CSV.
// Without a column name, BIDS, biosig and xdf take the first column, channel or stream saying skin
// conductance (named SC, or holding EDA or GSR, any case).
// biosig: EDF, BDF, GDF, BIOPAC AcqKnowledge and the other formats of libbiosig, the channel
// chosen by label (automatic: by the extensions .edf, .bdf, .gdf, .acq).
// xdf: Lab Streaming Layer recordings through libxdf: the stream named or typed as `stream` says
// (else the first whose name or type says skin conductance), its channel labelled `column`
// (else the first saying skin conductance, else the first); time from the stream's first time
// stamp, clock offsets applied, at its nominal rate.
// biotrace: a BioTrace+ / NeXus "RAW Data export file (tab separated)" (English or German):
// the rate from its "Output rate:" line, the signals' labels on line 12, the samples from
// line 15, its two footer lines left out (the layout Ledalab's importer reads); the column
// named `column`, else the first saying skin conductance (SC/GSR); t = i / rate; its
// Events column can be the marker column. automatic: by its first line.
enum class RecordingFormat { automatic, csv, e4, bids, biosig, xdf, biotrace };

struct ReadOptions {
  RecordingFormat format = RecordingFormat::automatic;
  std::string column = "sc_uS";  // E4: its one column; BIDS: one of Columns
  std::string stream;            // xdf: the stream's name or type
  // CSV: the first line is data, not a header (its columns are numbered from 1); the time
  // column (a name or a number; default: t_s, else one named time), renamed t_s. `column`
  // may be a number too. (eda/text_export.hpp)
  bool no_header = false;
  std::string time_column;
  // CSV: a column of event markers (a name or a number), each non-empty cell that is not 0
  // an event at its row's time, labelled with the cell (Ledalab's text type 1 event column,
  // BioTrace's Events).
  std::string events_column;
  double rate_hz = 0.0;                // > 0: t = i / rate_hz, for a file without a t_s column
  bool ignore_time = false;            // with rate_hz: a t_s column is there but replaced
  double seconds_per_time_unit = 1.0;  // t_s in ms: 1e-3
  // The conductance's unit as the user states it; it overrides a unit the file states (with a
  // warning where they differ). Without it: the file's (EDF physical dimension, BIDS
  // sidecar Units, XDF channel unit), else uS. A stated unit that is neither conductance nor
  // resistance is refused.
  std::optional<ConductanceUnit> sc_unit;
  // > 0: time stamps with jitter or dropped samples are brought onto the grid
  // t0 + k / resample_hz by linear interpolation; a step longer than max_gap_s splits the
  // recording into segments (Recording::segment_starts), each on its own grid.
  double resample_hz = 0.0;
  double max_gap_s = 1.0;
};

// The rates of EDA that time stamps can plausibly imply (Hz): outside, the unit is wrong.
inline constexpr double kPlausibleRateLow_Hz = 1.0, kPlausibleRateHigh_Hz = 1e5;

// A CSV with the conductance in the options' column and either a t_s column of uniform
// time stamps (the rate: rate_of; a step more than 1% off their median spacing is an error
// naming the line) or, with a rate, no time column. Exports such as NeuroKit's have an
// EDA column and no time. Error(usage) for a rate given with a t_s column (unless
// ignore_time: then t = i / rate); Error(data), naming the option that fixes it, for a
// rate the time stamps imply outside 1 Hz to 100 kHz (a time unit to state) or a conductance
// outside 0 to 100 uS (a conductance unit to state).
Recording read_recording(const std::string& path, const ReadOptions& options);

// The files read_recording reads for `path`: the file, and a BIDS recording's sidecar.
std::vector<std::string> files_read(const std::string& path, const ReadOptions& options);

// The decomposition as CSV, written to `out` a block of rows at a time: t_s, sc_uS,
// tonic_uS, phasic_uS, driver (uS/s).
void write_decomposition_csv(std::ostream& out, const Recording& recording, const Decomposition& d);

// The report: the recording (file, format, channel, start, duration, rate), method, tau,
// criteria, the SCR list and the run's options; for a recording split into segments, each
// segment's span, tau and SCR count; the plausibility warnings of the run.
io::Json report_json(const std::string& method, const Recording& recording, const Decomposition& d,
                     const io::Json& options, const std::vector<SegmentReport>& segments = {},
                     const std::vector<std::string>& warnings = {});

}  // namespace saferoute::eda
