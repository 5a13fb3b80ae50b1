#include "eda/plot.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/file.hpp"
#include "io/log.hpp"

namespace saferoute::eda {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxPoints = 20000;  // plotted samples: beyond, lines merge anyway

// gnuplot's single-quoted string: a quote is doubled.
// A Unix time as the UTC clock time ("2017-05-22 06:35:25 UTC").
std::string clock_time(double unix_s) {
  const auto seconds = static_cast<std::time_t>(std::floor(unix_s));
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &utc);
  return text;
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw io::Error(io::ExitCode::io, "cannot write a plot's data", {path.string()});
}

}  // namespace

void check_plot_path(const std::string& path) {
  if (path.empty()) return;
  const std::string extension = fs::path(path).extension().string();
  if (extension != ".png" && extension != ".pdf")
    io::fail_usage(io::option("plot") + ": the file must end in .png or .pdf: " + path);
}

std::string plot_title(const std::string& name, const std::string& method, const Decomposition& d) {
  return name + ": " + method + ", tau " + io::format_general(d.tau1_s, 3) + ", " +
         io::format_general(d.tau2_s, 3) + " s, " + std::to_string(d.scrs.size()) + " SCRs";
}

std::string draw_plot(const std::string& path, const std::string& title, const Recording& r,
                      const Decomposition& d, const std::vector<Event>& events,
                      const EventWindow& w, const std::vector<Artefact>& artefacts) {
  check_plot_path(path);
  const std::string extension = fs::path(path).extension().string();
  // A folder of its own per plot (a folder run draws on several threads at once).
  std::string name = (fs::temp_directory_path() / "eda-plot.XXXXXX").string();
  if (::mkdtemp(name.data()) == nullptr)
    throw io::Error(io::ExitCode::io,
                    "cannot create a temporary folder in " + fs::temp_directory_path().string());
  const fs::path folder = name;
  std::error_code ec;
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{folder};
  // Time from the recording's start: an E4's Unix seconds would label every tick 1.5e9.
  const double t0 = r.t_s.front();
  const auto from_start = [&](double t) { return io::format_fixed(t - t0, 4); };
  const std::size_t step = std::max<std::size_t>(1, r.t_s.size() / kMaxPoints);
  std::string samples;
  for (std::size_t i = 0; i < r.t_s.size(); i += step) {
    samples += from_start(r.t_s[i]) + ' ' + io::format_fixed(r.sc_uS[i], 6) + ' ' +
               io::format_fixed(d.tonic_uS[i], 6) + ' ' + io::format_fixed(d.driver[i], 6) + '\n';
  }
  std::string scrs;
  for (const Scr& s : d.scrs) {
    // By time, not by index: a recording in segments has gaps in t_s.
    const auto at = std::lower_bound(r.t_s.begin(), r.t_s.end(), r.t_s.front() + s.peak_s);
    const auto i = std::min(r.t_s.size() - 1, static_cast<std::size_t>(at - r.t_s.begin()));
    scrs += io::format_fixed(s.peak_s, 4) + ' ' + io::format_fixed(d.driver[i], 6) + '\n';
  }
  write_file(folder / "samples.dat", samples);
  write_file(folder / "scrs.dat", scrs.empty() ? std::string("nan nan\n") : scrs);
  const std::string target = (folder / ("plot" + extension)).string();
  const std::string terminal = extension == ".png" ? "pngcairo size 1400,800 font 'Sans,11'"
                                                   : "pdfcairo size 14,8 font 'Sans,9'";
  const std::string data = (folder / "").string();
  std::string script;
  script += "set terminal " + terminal + " noenhanced\n";
  script += "set output " + quoted(target) + "\n";
  script += "set key outside right top box opaque\nset grid lc rgb '#dddddd'\n";
  // The same margins for both panels, so that their time axes line up.
  script += "set lmargin at screen 0.07\nset rmargin at screen 0.8\n";
  // Each artefact shaded, each event's onset a line with its label and its measurement
  // window shaded, on both panels.
  for (const Artefact& a : artefacts) {
    script += "set object rectangle from " + from_start(a.start_s) + ", graph 0 to " +
              from_start(a.end_s) +
              ", graph 1 behind fillcolor rgb '#d62728' fillstyle transparent solid 0.12 "
              "noborder\n";
  }
  for (const Event& e : events) {
    const std::string onset = from_start(e.onset_s);
    script +=
        "set object rectangle from " + from_start(e.onset_s + w.from_s) + ", graph 0 to " +
        from_start(e.onset_s + w.to_s) +
        ", graph 1 behind fillcolor rgb '#9467bd' fillstyle transparent solid 0.15 noborder\n";
    script += "set arrow from " + onset + ", graph 0 to " + onset +
              ", graph 1 nohead lc rgb '#9467bd' dashtype 2\n";
    if (!e.label.empty()) {
      script += "set label " + quoted(e.label) + " at " + onset +
                ", graph 0.97 left offset 0.3,0 font ',8' tc rgb '#6a3d9a'\n";
    }
  }
  const std::string start =
      t0 > 1e9 ? "start " + clock_time(t0) : "start at t_s " + io::format_general(t0, 8) + " s";
  script += "set multiplot layout 2,1 title " + quoted(title + " (" + start + ")") + "\n";
  script += "set xlabel 'time from the start (s)'\nset ylabel 'skin conductance (uS)'\n";
  script += "plot " + quoted(data + "samples.dat") +
            " using 1:2 with lines lw 1.5 lc rgb '#444444' title 'SC', \\\n"
            "     '' using 1:3 with lines lw 1.5 lc rgb '#1f77b4' title 'tonic'\n";
  script += "set ylabel 'phasic driver (uS/s)'\n";
  script += "plot " + quoted(data + "samples.dat") +
            " using 1:4 with lines lc rgb '#2ca02c' title 'driver', \\\n"
            "     " +
            quoted(data + "scrs.dat") +
            " using 1:2 with points pt 7 ps 0.6 lc rgb '#d62728' title " +
            quoted("SCRs >= " + io::format_general(w.scr_min_uS, 3) + " uS") + "\n";
  script += "unset multiplot\n";
  write_file(folder / "plot.gp", script);
  const std::string command = "gnuplot " + quoted((folder / "plot.gp").string()) + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw io::Error(io::ExitCode::io, "cannot run gnuplot");
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  if (status != 0 || !fs::exists(target)) {
    fs::remove(target, ec);
    throw io::Error(io::ExitCode::io,
                    status == 127 * 256 ? "gnuplot is not installed (scripts/install-deps installs "
                                          "gnuplot-nox)"
                                        : "gnuplot failed: " + output,
                    {path});
  }
  return io::read_text(target);
}

}  // namespace saferoute::eda
