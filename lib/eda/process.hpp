// One recording from file to results, as eda-preprocess does it, and a folder of them:
// read (any format of eda/recording), decompose by the chosen method, measure the event
// windows. The tool only turns its options into ProcessOptions (and SharedSettings).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "eda/artefacts.hpp"
#include "eda/cda.hpp"
#include "eda/cvx.hpp"
#include "eda/events.hpp"
#include "eda/highpass.hpp"
#include "eda/recording.hpp"
#include "io/json.hpp"

namespace saferoute::eda {

enum class Method { cda, cvx, highpass };

struct ProcessOptions {
  Method method = Method::cda;
  CdaOptions cda;
  CvxOptions cvx;
  HighpassOptions highpass;
  ReadOptions reading;
  EventWindow window;
  ArtefactHandling artefacts = ArtefactHandling::repair;
  ArtefactRules artefact_rules;
};

// A recording split into segments (ReadOptions::resample_hz, max_gap_s) is decomposed
// segment by segment: the decomposition's series and SCR list are theirs joined, its tau
// and criteria the longest segment's, `segments` each one's own; an event is measured in
// the segment its window meets (one meeting none is left out with a warning).
struct Processed {
  Recording recording;
  Decomposition decomposition;
  EventFile events;
  std::vector<EventMeasures> measures;  // with an events file, in its order
  std::vector<SegmentReport> segments;  // empty for a recording in one piece
  std::vector<std::string> warnings;    // the plausibility checks that failed (also logged)
  // The artefacts found (eda/artefacts.hpp), and the SCRs and events they cost: an SCR whose
  // onset or peak lies in one, an event whose window meets one, left out.
  std::vector<Artefact> artefacts;
  std::size_t scrs_in_artefacts = 0, events_in_artefacts = 0;
};

// The report of a processed recording (report_json) with its artefacts (how they were
// handled, each interval, the time flagged and what was left out), as eda-preprocess writes it.
io::Json report_of(const Processed& p, const ProcessOptions& options);

// What eda-preprocess takes once for every method: the Bateman response's time constants
// (s), where given (cda: the fit's starting values; else each method's defaults; the
// high-pass driver takes cda's), and one SCR rule, whose smallest amplitude is also the
// event windows' count threshold.
struct SharedSettings {
  std::optional<double> tau1_s, tau2_s;
  ScrRule scr;
};
// `options` with `shared` set into every method's settings; a usage error unless the
// chosen method's tau1 is below its tau2.
void apply_shared(ProcessOptions& options, const SharedSettings& shared);

const char* method_name(Method method);
// The method's settings as used on a recording at `rate_hz` (cda analyses at the lower of
// its analysis rate and that), as the report records them.
io::Json method_options(const ProcessOptions& options, double rate_hz);

// The heap a run on the file at `path` uses, from the file's size (0 for stdin or a file
// that is not there): eight times it, measured on CSV recordings at 100 Hz (recording A,
// 0.28 MB, needs 2 MB; B, 0.60 MB, 5 MB), for cli::prefault_heap.
std::size_t working_memory_bytes(const std::string& path);

// `events_path` may be empty. The events file is read before the decomposition, so that a
// bad one fails fast.
Processed process_recording(const std::string& path, const std::string& events_path,
                            const ProcessOptions& options);

// A folder and the folders below it (hidden ones and out_dir left out): every recording (by
// extension: .csv, .tsv, .txt, their .gz, .edf, .bdf, .gdf, .acq, .xdf) decomposed into
// out_dir as <name>.csv and <name>.json (all of a recording's outputs or none), <name> its
// stem under the folders below the batch's (out_dir/sub-01/ses-1/..., an E4 session's
// s1/EDA), each with its events (BIDS's sibling *_events.tsv for a *_physio file, else
// <name>_events.tsv or .csv beside it, else `events_path` for all). Files that are no
// recordings are skipped with the reason (events files, BIDS's participants and scans
// tables, an E4 session's ACC, BVP, HR, IBI, TEMP and tags beside its EDA.csv, a summary).
// With `plots` "png" or "pdf", each recording is drawn into <name>.png or .pdf too
// (draw_plot). Before any work, Error(usage) when two recordings share a name (P01.csv and
// P01.tsv) or an output would land on an input (a recording, a BIDS sidecar, an events file;
// -o onto the folder itself): nothing is written. On `threads` threads (0: all cores). A
// recording that fails is reported on stderr and in the summary, and the others go on.
// Writes the summary to summary_path(out_dir): one row per recording and event
// (long format; one row with empty event cells for a recording without events), then one
// per skipped file: recording, status (ok, "failed: why", "skipped: why"), method (empty
// unless ok), tau1_s, tau2_s, scr_count, then the event's onset_s, label,
// scr_count_window, amplitude_sum_uS, iscr_uS, latency_s. Returns the counts.
struct BatchCounts {
  std::size_t decomposed = 0, skipped = 0, failed = 0;
};
BatchCounts process_folder(const std::string& folder, const std::string& out_dir,
                           const std::string& events_path, const ProcessOptions& options,
                           int threads = 0, const std::string& plots = "");

// OUTDIR/summary.csv.
std::string summary_path(const std::string& out_dir);

}  // namespace saferoute::eda
