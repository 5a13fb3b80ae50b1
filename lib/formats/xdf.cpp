#include "formats/xdf.hpp"

#include <xdf.h>

#include <iostream>
#include <mutex>
#include <sstream>

#include "io/error.hpp"
#include "io/file.hpp"

namespace saferoute::formats {

std::vector<XdfStream> read_xdf(const std::string& path) {
  static std::mutex library;
  const std::lock_guard<std::mutex> one_at_a_time(library);
  const std::string source = io::display_name(path);
  if (!io::file_exists(path)) throw io::Error(io::ExitCode::no_input, "no such file", {source});
  Xdf xdf;
  int rc = 0;
  {
    std::ostringstream quiet;
    std::streambuf* saved = std::cout.rdbuf(quiet.rdbuf());
    try {
      rc = xdf.load_xdf(path);
    } catch (...) {  // libxdf throws whatever its parsing meets
      rc = -1;
    }
    std::cout.rdbuf(saved);
  }
  if (rc != 0 || xdf.streams.empty()) io::fail_data("not an XDF file libxdf can read", {source});
  std::vector<XdfStream> out;
  for (const Xdf::Stream& s : xdf.streams) {
    XdfStream x{s.info.name, s.info.type, s.info.nominal_srate, {}, s.time_stamps, {}};
    for (std::size_t c = 0; c < s.time_series.size(); ++c) {
      std::string label;
      if (c < s.info.channels.size()) {
        const auto found = s.info.channels[c].find("label");
        if (found != s.info.channels[c].end()) label = found->second;
      }
      x.labels.push_back(label);
      x.channels.emplace_back(s.time_series[c].begin(), s.time_series[c].end());
    }
    out.push_back(std::move(x));
  }
  return out;
}

std::string describe_streams(const std::vector<XdfStream>& streams) {
  std::string names;
  for (const XdfStream& s : streams)
    names += (names.empty() ? "" : ", ") + s.name + " (" + s.type + ")";
  return names;
}

const XdfStream* find_stream(const std::vector<XdfStream>& streams, const std::string& wanted,
                             const std::function<bool(const XdfStream&)>& guess) {
  for (const XdfStream& s : streams) {
    if (s.channels.empty() || s.channels.front().empty()) continue;
    if (wanted.empty() ? guess(s) : s.name == wanted || s.type == wanted) return &s;
  }
  return nullptr;
}

}  // namespace saferoute::formats
