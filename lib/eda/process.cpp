#include "eda/process.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "eda/plausibility.hpp"
#include "eda/plot.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/json.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "model/parallel.hpp"

namespace saferoute::eda {
namespace fs = std::filesystem;

const char* method_name(Method m) {
  switch (m) {
    case Method::cda:
      return "cda";
    case Method::cvx:
      return "cvx";
    case Method::highpass:
      break;
  }
  return "highpass";
}

void apply_shared(ProcessOptions& o, const SharedSettings& shared) {
  if (shared.tau1_s) o.cda.tau1_s = o.cvx.tau1_s = *shared.tau1_s;
  if (shared.tau2_s) o.cda.tau2_s = o.cvx.tau2_s = *shared.tau2_s;
  o.highpass.tau1_s = o.cda.tau1_s;
  o.highpass.tau2_s = o.cda.tau2_s;
  o.cda.scr = o.cvx.scr = o.highpass.scr = shared.scr;
  o.window.scr_min_uS = shared.scr.min_amplitude_uS;
  const bool ordered =
      o.method == Method::cvx ? o.cvx.tau1_s < o.cvx.tau2_s : o.cda.tau1_s < o.cda.tau2_s;
  if (!ordered) io::fail_usage(io::option("tau1") + " must be below " + io::option("tau2"));
}

io::Json method_options(const ProcessOptions& o, double rate_hz) {
  switch (o.method) {
    case Method::cda:
      return {{"fit_tau", o.cda.fit_tau},
              {"criterion", o.cda.criterion == FitCriterion::ledalab ? "ledalab" : "analysis"},
              // As cda uses it: its setting or the recording's own rate, the lower.
              {"analysis_rate_hz", std::min(o.cda.analysis_rate_hz, rate_hz)},
              {"smoothing_sd_s", o.cda.smoothing_sd_s},
              {"tonic_grid_s", o.cda.tonic_grid_s},
              {"tonic_window_s", o.cda.tonic_window_s},
              {"impulse_threshold_uS_s", o.cda.impulse_threshold}};
    case Method::cvx:
      return {{"alpha", o.cvx.alpha},
              {"gamma", o.cvx.gamma},
              {"knot_spacing_s", o.cvx.knot_spacing_s},
              {"tolerance", o.cvx.tolerance}};
    case Method::highpass:
      break;
  }
  return {{"cutoff_hz", o.highpass.cutoff_hz}, {"smoothing_sd_s", o.highpass.smoothing_sd_s}};
}

namespace {

Decomposition decompose_samples(const Recording& r, const ProcessOptions& o) {
  switch (o.method) {
    case Method::cda:
      return cda(r.sc_uS, r.rate_hz, o.cda);
    case Method::cvx:
      return cvx(r.sc_uS, r.rate_hz, o.cvx);
    case Method::highpass:
      break;
  }
  return highpass(r.sc_uS, r.rate_hz, o.highpass);
}

// The methods know samples, not files: a failure that names no file names the recording and
// its length.
Decomposition decompose(const Recording& r, const ProcessOptions& o) {
  try {
    return decompose_samples(r, o);
  } catch (const io::Error& e) {
    if (!e.where().file.empty() || r.origin.file.empty()) throw;
    const double length_s = static_cast<double>(r.sc_uS.size()) / r.rate_hz;
    throw io::Error(e.code(),
                    e.message() + " (the recording has " + io::format_general(length_s, 4) +
                        " s at " + io::format_general(r.rate_hz, 6) + " Hz)",
                    {r.origin.file});
  }
}

// The later segment's series and SCRs after the earlier's; its SCR times from the
// recording's start (`offset_s` later than its own).
void append(Decomposition& whole, const Decomposition& part, double offset_s) {
  const auto join = [](std::vector<double>& a, const std::vector<double>& b) {
    a.insert(a.end(), b.begin(), b.end());
  };
  join(whole.driver, part.driver);
  join(whole.tonic_driver, part.tonic_driver);
  join(whole.tonic_uS, part.tonic_uS);
  join(whole.phasic_uS, part.phasic_uS);
  for (Scr scr : part.scrs) {
    scr.onset_s += offset_s;
    scr.peak_s += offset_s;
    whole.scrs.push_back(scr);
  }
  whole.evaluations += part.evaluations;
  whole.qp_objective += part.qp_objective;
  whole.solver_iterations += part.solver_iterations;
}

double minimum_s(const ProcessOptions& o) {
  switch (o.method) {
    case Method::cda:
      return cda_minimum_s(o.cda);
    case Method::cvx:
      return cvx_minimum_s(o.cvx);
    case Method::highpass:
      break;
  }
  return highpass_minimum_s(o.highpass);
}

// The segments long enough for the method (the others left out with a warning), and the
// recording made of them.
std::vector<Recording> decomposable(Recording& whole, const ProcessOptions& o) {
  std::vector<Recording> kept;
  Recording joined{{}, {}, whole.rate_hz, {}, whole.origin, whole.markers};
  for (Recording& part : segments(whole)) {
    const double span = static_cast<double>(part.t_s.size()) / part.rate_hz;
    if (span < minimum_s(o)) {
      io::warn("the segment from " + io::format_general(part.t_s.front(), 6) + " to " +
               io::format_general(part.t_s.back(), 6) + " s is shorter than the " +
               io::format_general(minimum_s(o), 4) + " s that " + method_name(o.method) +
               " needs: left out");
      continue;
    }
    joined.segment_starts.push_back(joined.t_s.size());
    joined.t_s.insert(joined.t_s.end(), part.t_s.begin(), part.t_s.end());
    joined.sc_uS.insert(joined.sc_uS.end(), part.sc_uS.begin(), part.sc_uS.end());
    kept.push_back(std::move(part));
  }
  if (kept.empty())
    io::fail_data("no segment between the gaps is as long as the " +
                  io::format_general(minimum_s(o), 4) + " s that " + method_name(o.method) +
                  " needs (a longer " + io::option("max-gap") + " bridges the gaps)");
  whole = std::move(joined);
  return kept;
}

bool window_meets(const Recording& r, const Event& e, const EventWindow& w) {
  return e.onset_s + w.to_s > r.t_s.front() && e.onset_s + w.from_s < r.t_s.back();
}

void process_segments(Processed& p, const std::vector<Recording>& parts, const ProcessOptions& o) {
  // Each event in the first segment its window meets, by its index in the file.
  std::vector<std::vector<std::size_t>> assigned(parts.size());
  for (std::size_t i = 0; i < p.events.events.size(); ++i) {
    const Event& e = p.events.events[i];
    const auto k = std::find_if(parts.begin(), parts.end(),
                                [&](const Recording& r) { return window_meets(r, e, o.window); });
    if (k == parts.end()) {
      io::warn("the window of the event at " + io::format_general(e.onset_s, 6) + " s" +
               (e.label.empty() ? "" : " (" + e.label + ")") +
               " lies in no segment of the recording: left out");
      continue;
    }
    assigned[static_cast<std::size_t>(k - parts.begin())].push_back(i);
  }
  std::vector<std::optional<EventMeasures>> by_index(p.events.events.size());
  std::size_t longest = 0;
  Decomposition& whole = p.decomposition;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Recording& part = parts[k];
    const Decomposition d = decompose(part, o);
    append(whole, d, part.t_s.front() - p.recording.t_s.front());
    p.segments.push_back(
        {part.t_s.front(), part.t_s.back(), part.t_s.size(), d.tau1_s, d.tau2_s, d.scrs.size()});
    if (part.t_s.size() > parts[longest].t_s.size() || k == 0) {
      longest = k;
      whole.tau1_s = d.tau1_s;
      whole.tau2_s = d.tau2_s;
      whole.criteria = d.criteria;
      whole.ledalab = d.ledalab;
    }
    std::vector<Event> events;
    for (std::size_t i : assigned[k]) events.push_back(p.events.events[i]);
    const std::vector<EventMeasures> measures = event_measures(part, d, events, o.window);
    for (std::size_t j = 0; j < measures.size(); ++j) by_index[assigned[k][j]] = measures[j];
  }
  for (auto& m : by_index)
    if (m) p.measures.push_back(std::move(*m));
}

}  // namespace

std::size_t working_memory_bytes(const std::string& path) {
  constexpr std::uintmax_t kPerFileByte = 8;
  std::error_code ec;
  const std::uintmax_t size = path == "-" ? 0 : fs::file_size(path, ec);
  return ec ? 0 : static_cast<std::size_t>(kPerFileByte * size);
}

namespace {

// Artefacts found, reported, and (with repair) interpolated across.
void handle_artefacts(Processed& p, const ProcessOptions& o) {
  if (o.artefacts == ArtefactHandling::off) return;
  p.artefacts = find_artefacts(p.recording, o.artefact_rules);
  if (p.artefacts.empty()) return;
  const double flagged_s = flagged_seconds(p.artefacts);
  const Recording& r = p.recording;
  io::warn(r.origin.file + ": " + std::to_string(p.artefacts.size()) + " artefact" +
           (p.artefacts.size() == 1 ? "" : "s") + ", " + io::format_general(flagged_s, 4) +
           " s of " + io::format_general(r.t_s.back() - r.t_s.front(), 5) + " s (the first at " +
           io::format_general(p.artefacts.front().start_s, 8) +
           " s: " + p.artefacts.front().reason + "), " +
           (o.artefacts == ArtefactHandling::repair ? "interpolated across"
                                                    : "flagged, decomposed as they are") +
           "; their SCRs and events are left out");
  if (o.artefacts == ArtefactHandling::repair) repair_artefacts(p.recording, p.artefacts);
}

// Events whose window meets an artefact, left out with a warning each.
void drop_events_in_artefacts(Processed& p, const EventWindow& w) {
  std::vector<Event>& events = p.events.events;
  const std::size_t before = events.size();
  std::erase_if(events, [&](const Event& e) {
    const double from = e.onset_s + w.from_s, to = e.onset_s + w.to_s;
    const bool met = std::any_of(p.artefacts.begin(), p.artefacts.end(), [&](const Artefact& a) {
      return from <= a.end_s && to >= a.start_s;
    });
    if (met) {
      io::warn("the window of the event at " + io::format_general(e.onset_s, 6) + " s" +
               (e.label.empty() ? "" : " (" + e.label + ")") + " meets an artefact: left out");
    }
    return met;
  });
  p.events_in_artefacts = before - events.size();
}

// The report's "artefacts": how they were handled, each interval, the time flagged and what
// was left out.
io::Json artefacts_json(const Processed& p, ArtefactHandling handling) {
  io::Json intervals = io::Json::array();
  for (const Artefact& a : p.artefacts)
    intervals.push_back({{"start_s", a.start_s}, {"end_s", a.end_s}, {"reason", a.reason}});
  const char* name = handling == ArtefactHandling::repair ? "repair"
                     : handling == ArtefactHandling::flag ? "flag"
                                                          : "off";
  return {{"handling", name},
          {"intervals", intervals},
          {"flagged_s", flagged_seconds(p.artefacts)},
          {"scrs_left_out", p.scrs_in_artefacts},
          {"events_left_out", p.events_in_artefacts}};
}

}  // namespace

io::Json report_of(const Processed& p, const ProcessOptions& o) {
  io::Json report = report_json(method_name(o.method), p.recording, p.decomposition,
                                method_options(o, p.recording.rate_hz), p.segments, p.warnings);
  report["artefacts"] = artefacts_json(p, o.artefacts);
  return report;
}

Processed process_recording(const std::string& path, const std::string& events_path,
                            const ProcessOptions& o) {
  Processed p;
  p.recording = read_recording(path, o.reading);
  handle_artefacts(p, o);
  if (!events_path.empty() && !o.reading.events_column.empty())
    io::fail_usage("events come from a file or from the recording's marker column, not both");
  if (!events_path.empty()) p.events = read_events(events_path);
  if (!o.reading.events_column.empty()) p.events.events = marker_events(p.recording);
  const bool has_events = !events_path.empty() || !o.reading.events_column.empty();
  drop_events_in_artefacts(p, o.window);
  const std::vector<Recording> parts = p.recording.segment_starts.size() > 1
                                           ? decomposable(p.recording, o)
                                           : std::vector<Recording>{};
  if (parts.size() > 1) {
    process_segments(p, parts, o);
  } else {
    p.decomposition = decompose(p.recording, o);
    if (has_events)
      p.measures = event_measures(p.recording, p.decomposition, p.events.events, o.window);
  }
  p.scrs_in_artefacts = drop_scrs_in_artefacts(p.decomposition, p.recording, p.artefacts);
  p.warnings =
      plausibility_warnings(p.recording, p.decomposition, o.method == Method::cda && o.cda.fit_tau);
  for (std::string& w : p.warnings) {
    io::warn(p.recording.origin.file + ": " + w);
    w = io::spelled(w);  // for the report
  }
  return p;
}

namespace {

// The recording's name without its extensions (".csv.gz" whole).
std::string stem_of(const fs::path& p) {
  std::string name = p.filename().string();
  if (name.ends_with(".gz")) name.resize(name.size() - 3);
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

// Whether a file of the folder has a recording's extension (and is not one being written).
bool has_recording_extension(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.find(".tmp.") != std::string::npos) return false;
  for (const char* e : {".csv", ".tsv", ".txt", ".csv.gz", ".tsv.gz", ".txt.gz", ".edf", ".bdf",
                        ".gdf", ".acq", ".xdf", ".EDF", ".BDF", ".GDF", ".ACQ", ".XDF"})
    if (name.ends_with(e)) return true;
  return false;
}

// Why a file with a recording's extension is not one to decompose, or "" when it is one:
// events files, BIDS's tables that are not recordings, E4's other signals, a previous
// batch's summary.
std::string not_a_recording(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.find("events") != std::string::npos) return "an events file";
  for (const char* table : {"participants.tsv", "_scans.tsv", "_sessions.tsv", "_channels.tsv",
                            "_electrodes.tsv", "summary.csv"})
    if (name.ends_with(table)) return "a table, not a recording";
  // An Empatica session folder: EDA.csv beside ACC, BVP, HR, IBI, TEMP and tags.
  for (const char* e4 : {"ACC.csv", "BVP.csv", "HR.csv", "IBI.csv", "TEMP.csv", "tags.csv"})
    if (name == e4 && io::file_exists((p.parent_path() / "EDA.csv").string()))
      return "another signal of an E4 session";
  return {};
}

std::string events_of(const fs::path& recording, const std::string& fallback) {
  const std::string stem = stem_of(recording);
  std::vector<fs::path> candidates;
  const auto physio = stem.rfind("_physio");
  if (physio != std::string::npos)
    candidates.push_back(recording.parent_path() / (stem.substr(0, physio) + "_events.tsv"));
  for (const char* e : {"_events.tsv", "_events.csv"})
    candidates.push_back(recording.parent_path() / (stem + e));
  for (const fs::path& c : candidates)
    if (io::file_exists(c.string())) return c.string();
  return fallback;
}

// One recording of a folder and what it becomes.
struct BatchItem {
  fs::path recording;
  std::string events;  // its events file, or the one for all, or ""
  std::string name;    // the outputs' stem, with the folders below the batch's ("ses-1/EDA")
  fs::path base;       // out_dir / name
};

// The files below `folder` (any depth; hidden folders and `skip`, the output folder, left
// out), in order.
std::vector<fs::path> files_below(const fs::path& folder, const fs::path& skip) {
  std::vector<fs::path> files;
  std::error_code ec;
  const fs::path skipped = fs::weakly_canonical(skip, ec);
  for (auto it = fs::recursive_directory_iterator(folder, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const bool hidden = it->path().filename().string().starts_with(".");
    if (it->is_directory(ec) && (hidden || fs::weakly_canonical(it->path(), ec) == skipped)) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file(ec) && !hidden) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A file of the folder that is not a recording, by its path below the folder, and why.
struct SkippedFile {
  std::string file, why;
};

struct Outcome {
  std::string status = "ok";
  Processed processed;
};

// Every recording of `folder` with its outputs, checked before anything is written: two
// recordings of one name (P01.csv and P01.tsv), or an output that is an input (a recording,
// a BIDS sidecar, an events file: -o onto the folder itself), refuse the whole batch.
std::vector<BatchItem> plan_batch(const std::string& folder, const std::string& out_dir,
                                  const std::string& events_path, const ProcessOptions& o,
                                  const std::string& plots, std::vector<SkippedFile>& skipped) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw io::Error(io::ExitCode::no_input, "no such folder", {folder});
  std::vector<fs::path> files;
  for (const fs::path& file : files_below(folder, out_dir)) {
    if (!has_recording_extension(file)) continue;
    std::string why = not_a_recording(file);
    if (why.empty()) {
      files.push_back(file);
    } else {
      skipped.push_back({fs::relative(file, folder, ec).string(), std::move(why)});
    }
  }
  if (files.empty()) io::fail_data("no recordings in the folder or below it", {folder});
  std::vector<BatchItem> items;
  std::map<std::string, fs::path> by_name;
  std::vector<io::NamedFile> inputs, outputs{{"the summary", summary_path(out_dir)}};
  if (!events_path.empty()) inputs.push_back({io::option("events"), events_path});
  for (const fs::path& file : files) {
    const fs::path below = fs::relative(file.parent_path(), folder, ec);
    const std::string name =
        below.empty() || below == "." ? stem_of(file) : (below / stem_of(file)).generic_string();
    BatchItem item{file, events_of(file, events_path), name, {}};
    item.base = fs::path(out_dir) / item.name;
    if (const auto [at, added] = by_name.emplace(item.name, file); !added)
      io::fail_usage("the recordings " + at->second.string() + " and " + file.string() +
                     " would both be written as " + item.base.string() +
                     ".csv and .json: rename one, or decompose them into separate folders");
    for (const std::string& read : files_read(file.string(), o.reading))
      inputs.push_back({read == file.string() ? "the recording" : "its sidecar", read});
    if (!item.events.empty()) inputs.push_back({"the events", item.events});
    for (const std::string& extension : {std::string("csv"), std::string("json"), plots})
      if (!extension.empty())
        outputs.push_back({"the output", item.base.string() + "." + extension});
    items.push_back(std::move(item));
  }
  io::check_no_overlap(inputs, outputs);
  return items;
}

// The recording's outputs, all or none: <name>.csv, <name>.json, and the plot (drawn first:
// if gnuplot fails, nothing of the recording is written).
void write_batch_outputs(const BatchItem& item, const Processed& p, const ProcessOptions& o,
                         const std::string& plots) {
  io::OutputSet outputs;
  if (!plots.empty()) {
    const std::string plot = item.base.string() + "." + plots;
    outputs.add_text(
        plot, draw_plot(plot, plot_title(item.name, method_name(o.method), p.decomposition),
                        p.recording, p.decomposition, p.events.events, o.window, p.artefacts));
  }
  outputs.add_generated(item.base.string() + ".csv", [&](std::ostream& csv) {
    write_decomposition_csv(csv, p.recording, p.decomposition);
  });
  outputs.add_text(item.base.string() + ".json",
                   io::json_text(report_of(p, o), item.base.string() + ".json"));
  outputs.commit();
}

}  // namespace

std::string summary_path(const std::string& out_dir) {
  return (fs::path(out_dir) / "summary.csv").string();
}

BatchCounts process_folder(const std::string& folder, const std::string& out_dir,
                           const std::string& events_path, const ProcessOptions& o, int threads,
                           const std::string& plots) {
  std::vector<SkippedFile> skipped;
  const std::vector<BatchItem> items = plan_batch(folder, out_dir, events_path, o, plots, skipped);
  for (const SkippedFile& s : skipped) io::info("skipped " + s.file + ": " + s.why);
  std::error_code ec;
  for (const BatchItem& item : items) {
    fs::create_directories(item.base.parent_path(), ec);
    if (ec) {
      throw io::Error(io::ExitCode::io, "cannot create the folder: " + ec.message(),
                      {item.base.parent_path().string()});
    }
  }
  std::vector<Outcome> outcomes(items.size());
  // The recordings are the lanes: each decomposition's own starts then run one by one.
  ProcessOptions one_lane = o;
  one_lane.cda.threads = 1;
  model::run_lanes(items.size(), threads, [&](std::size_t i) {
    Outcome& out = outcomes[i];
    try {
      out.processed = process_recording(items[i].recording.string(), items[i].events, one_lane);
      write_batch_outputs(items[i], out.processed, o, plots);
    } catch (const std::exception& e) {  // io::Error above all; one file never stops the rest
      out.status = "failed: " + io::spelled(e.what());
      // An io::Error's message starts with the file already.
      const std::string what = e.what(), file = items[i].recording.string();
      io::warn((what.starts_with(file) ? what : file + ": " + what) + " (skipped)");
    }
  });
  io::CsvWriter w({{"recording", 0},
                   {"status", 0},
                   {"method", 0},
                   {"tau1_s", 4},
                   {"tau2_s", 4},
                   {"scr_count", 0},
                   {"onset_s", 6},
                   {"label", 0},
                   {"scr_count_window", 0},
                   {"amplitude_sum_uS", 6},
                   {"iscr_uS", 6},
                   {"latency_s", 3}});
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Outcome& out = outcomes[i];
    const Decomposition& d = out.processed.decomposition;
    const auto head = [&] {
      w.add(items[i].name).add(out.status);
      if (out.status != "ok") {
        w.add_empty().add_empty().add_empty().add_empty();
      } else {
        w.add(method_name(o.method)).add(d.tau1_s).add(d.tau2_s);
        w.add(static_cast<long long>(d.scrs.size()));
      }
    };
    if (out.processed.measures.empty()) {
      head();
      for (int k = 0; k < 6; ++k) w.add_empty();
      w.end_row();
      continue;
    }
    for (const EventMeasures& m : out.processed.measures) {
      head();
      w.add(m.event.onset_s).add(m.event.label).add(m.scr_count);
      w.add(m.amplitude_sum_uS).add(m.integrated_driver_uS);
      if (m.scr_count > 0) {
        w.add(m.latency_s);
      } else {
        w.add_empty();
      }
      w.end_row();
    }
  }
  for (const SkippedFile& s : skipped) {
    w.add(s.file).add("skipped: " + s.why);
    for (int k = 0; k < 10; ++k) w.add_empty();
    w.end_row();
  }
  io::write_text(summary_path(out_dir), std::move(w).text());
  BatchCounts counts;
  counts.skipped = skipped.size();
  for (const Outcome& out : outcomes) ++(out.status == "ok" ? counts.decomposed : counts.failed);
  return counts;
}

}  // namespace saferoute::eda
