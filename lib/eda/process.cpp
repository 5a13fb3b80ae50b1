#include "eda/process.hpp"

#include <algorithm>
#include <filesystem>

#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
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

io::Json method_options(const ProcessOptions& o) {
  switch (o.method) {
    case Method::cda:
      return {{"fit_tau", o.cda.fit_tau},
              {"criterion", o.cda.criterion == FitCriterion::ledalab ? "ledalab" : "analysis"},
              {"analysis_rate_hz", o.cda.analysis_rate_hz},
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

Processed process_recording(const std::string& path, const std::string& events_path,
                            const ProcessOptions& o) {
  Processed p;
  p.recording = read_recording(path, o.reading);
  if (!events_path.empty()) p.events = read_events(events_path);
  const Recording& r = p.recording;
  switch (o.method) {
    case Method::cda:
      p.decomposition = cda(r.sc_uS, r.rate_hz, o.cda);
      break;
    case Method::cvx:
      p.decomposition = cvx(r.sc_uS, r.rate_hz, o.cvx);
      break;
    case Method::highpass:
      p.decomposition = highpass(r.sc_uS, r.rate_hz, o.highpass);
      break;
  }
  if (!events_path.empty())
    p.measures = event_measures(r, p.decomposition, p.events.events, o.window);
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

bool is_recording(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.find("events") != std::string::npos || name.find(".tmp.") != std::string::npos)
    return false;
  for (const char* e : {".csv", ".tsv", ".csv.gz", ".tsv.gz", ".edf", ".bdf", ".gdf", ".acq",
                        ".EDF", ".BDF", ".GDF", ".ACQ"})
    if (name.ends_with(e)) return true;
  return false;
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

struct Outcome {
  std::string name, status = "ok";
  Processed processed;
};

}  // namespace

std::string process_folder(const std::string& folder, const std::string& out_dir,
                           const std::string& events_path, const ProcessOptions& o, int threads) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw io::Error(io::ExitCode::no_input, "no such folder", {folder});
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file() && is_recording(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) io::fail_data("no recordings in the folder", {folder});
  fs::create_directories(out_dir, ec);
  if (ec) throw io::Error(io::ExitCode::io, "cannot create the folder: " + ec.message(), {out_dir});
  std::vector<Outcome> outcomes(files.size());
  model::run_lanes(files.size(), threads, [&](std::size_t i) {
    Outcome& out = outcomes[i];
    out.name = stem_of(files[i]);
    try {
      out.processed = process_recording(files[i].string(), events_of(files[i], events_path), o);
      const fs::path base = fs::path(out_dir) / out.name;
      io::write_text(base.string() + ".csv",
                     decomposition_csv(out.processed.recording, out.processed.decomposition));
      io::write_json(base.string() + ".json",
                     report_json(method_name(o.method), out.processed.recording,
                                 out.processed.decomposition, method_options(o)));
    } catch (const std::exception& e) {  // io::Error above all; one file never stops the rest
      out.status = std::string("failed: ") + e.what();
      io::warn(files[i].string() + ": " + e.what() + " (skipped)");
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
  for (const Outcome& out : outcomes) {
    const Decomposition& d = out.processed.decomposition;
    const auto head = [&] {
      w.add(out.name).add(out.status).add(method_name(o.method));
      if (out.status != "ok") {
        w.add_empty().add_empty().add_empty();
      } else {
        w.add(d.tau1_s).add(d.tau2_s).add(static_cast<long long>(d.scrs.size()));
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
  return w.text();
}

}  // namespace saferoute::eda
