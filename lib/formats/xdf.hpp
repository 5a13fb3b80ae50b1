// Lab Streaming Layer recordings (.xdf) through libxdf, for every tool that reads them
// (eda-preprocess's skin conductance, feature-extract's tracker streams).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace saferoute::formats {

struct XdfStream {
  std::string name, type;
  double nominal_rate_hz = 0.0;     // 0: irregular
  std::vector<std::string> labels;  // one per channel; "" where the file gives none
  std::vector<double> time_s;       // per sample, on the recording's clock (offsets applied)
  std::vector<std::vector<double>> channels;  // per channel; empty for string streams
  std::vector<std::string> units;  // one per channel, as labels; "" where the file gives none
  // A stream of strings (markers): each event's time (the recording's clock) and text.
  std::vector<std::pair<double, std::string>> events = {};
};

// Every stream of the file that holds samples (scan_xdf checks the file first; a stream
// without samples is left out with a warning), with libxdf's clock synchronisation
// applied; a pipe or a gzip file is read too. Error(no_input)
// for a missing file, Error(data) for one libxdf cannot read. libxdf keeps global state
// and prints its progress on stdout: one file is read at a time, and its messages are kept
// off the data.
std::vector<XdfStream> read_xdf(const std::string& path);

// "name (type), ..." of every stream, for messages.
std::string describe_streams(const std::vector<XdfStream>& streams);

// The first stream with samples whose name or type is `wanted`, or with `wanted` empty the
// first for which `guess` holds; nullptr if none.
const XdfStream* find_stream(const std::vector<XdfStream>& streams, const std::string& wanted,
                             const std::function<bool(const XdfStream&)>& guess);

}  // namespace saferoute::formats
