// saferoute-xdf.so: libxdf behind the C interface of xdf_plugin.h. Built on the shared C++
// runtime that libxdf needs; every exception stays in here.
#include "formats/xdf_plugin.h"

#include <xdf.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

void set_error(char* error, std::size_t size, const std::string& message) {
  if (size > 0) std::snprintf(error, size, "%s", message.c_str());
}

// libxdf's parse, its progress messages on std::cout (this runtime's) kept off stdout.
int load_quietly(Xdf& xdf, const std::string& path) {
  std::ostringstream quiet;
  std::streambuf* saved = std::cout.rdbuf(quiet.rdbuf());
  int rc = 0;
  try {
    rc = xdf.load_xdf(path);
  } catch (...) {  // libxdf throws whatever its parsing meets
    rc = -1;
  }
  std::cout.rdbuf(saved);
  return rc;
}

void report(const Xdf& xdf, std::size_t index, saferoute_xdf_stream_fn each, void* context) {
  const Xdf::Stream& s = xdf.streams[index];
  const std::size_t count = s.time_series.size();
  std::vector<std::string> labels(count), units(count);  // "" where the file gives none
  std::vector<const char*> label_texts(count), unit_texts(count);
  std::vector<const float*> channels(count);
  const auto field = [&](std::size_t c, const char* key) {
    if (c >= s.info.channels.size()) return std::string();
    const auto found = s.info.channels[c].find(key);
    return found != s.info.channels[c].end() ? found->second : std::string();
  };
  for (std::size_t c = 0; c < count; ++c) {
    labels[c] = field(c, "label");
    units[c] = field(c, "unit");
    label_texts[c] = labels[c].c_str();
    unit_texts[c] = units[c].c_str();
    channels[c] = s.time_series[c].data();
  }
  std::vector<const char*> event_names;
  std::vector<double> event_times;
  for (const auto& [event, stream] : xdf.eventMap) {
    if (stream != static_cast<int>(index)) continue;
    event_names.push_back(event.first.c_str());
    event_times.push_back(event.second);
  }
  const saferoute_xdf_stream view{s.info.name.c_str(),
                                  s.info.type.c_str(),
                                  s.info.nominal_srate,
                                  count,
                                  label_texts.data(),
                                  unit_texts.data(),
                                  s.time_stamps.size(),
                                  s.time_stamps.data(),
                                  count == 0 ? nullptr : channels.data(),
                                  event_names.size(),
                                  event_names.data(),
                                  event_times.data()};
  each(context, &view);
}

}  // namespace

extern "C" int saferoute_xdf_read(const char* path, saferoute_xdf_stream_fn each, void* context,
                                  char* error, std::size_t error_size) {
  try {
    Xdf xdf;
    if (load_quietly(xdf, path) != 0 || xdf.streams.empty()) {
      set_error(error, error_size, "not an XDF file libxdf can read");
      return 1;
    }
    for (std::size_t i = 0; i < xdf.streams.size(); ++i) report(xdf, i, each, context);
    return 0;
  } catch (const std::exception& e) {
    set_error(error, error_size, e.what());
  } catch (...) {
    set_error(error, error_size, "unknown failure");
  }
  return -1;
}
