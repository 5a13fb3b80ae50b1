#include "formats/xdf.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>

#include "formats/isolated.hpp"
#include "formats/xdf_chunks.hpp"
#include "formats/xdf_plugin.h"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/file.hpp"
#include "io/log.hpp"

namespace saferoute::formats {
namespace {

namespace fs = std::filesystem;

// Where the plugin is: beside the executable as installed (SAFEROUTE_PLUGIN_RELATIVE_DIR
// from the bin directory), else where this build put it (the tests' executables live
// elsewhere in the build tree).
std::vector<fs::path> plugin_candidates() {
  std::vector<fs::path> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path() / SAFEROUTE_PLUGIN_RELATIVE_DIR / "saferoute-xdf.so");
  out.emplace_back(SAFEROUTE_PLUGIN_BUILD_DIR "/saferoute-xdf.so");
  return out;
}

using ReadFunction = decltype(&saferoute_xdf_read);

// The plugin's reader, opened once; Error(software) naming the places tried if it is missing.
ReadFunction plugin_reader() {
  static const ReadFunction reader = [] {
    std::string tried;
    for (const fs::path& p : plugin_candidates()) {
      if (void* library = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL)) {
        if (void* f = dlsym(library, SAFEROUTE_XDF_READ_SYMBOL))
          return reinterpret_cast<ReadFunction>(f);
      }
      tried += (tried.empty() ? "" : "; ") + std::string(dlerror());
    }
    throw io::Error(io::ExitCode::software,
                    "cannot load saferoute's XDF plugin (" + tried + "): reinstall saferoute");
  }();
  return reader;
}

// The plugin's callback, in the reading child: packs each stream for the way back (a flag,
// then name, type, rate, time stamps, labels with units and channels; a zero flag ends the
// list).
// Nothing may unwind through the plugin, so a failure is kept and rethrown once the plugin
// has returned.
struct Collected {
  Packer packer;
  std::exception_ptr failure;
};
void collect(void* context, const saferoute_xdf_stream* s) {
  auto& out = *static_cast<Collected*>(context);
  if (out.failure) return;
  try {
    const std::size_t n = s->sample_count, channels = s->channels ? s->channel_count : 0;
    out.packer.reserve(256 + n * (sizeof(double) + channels * sizeof(float)));
    out.packer.count(1).text(s->name).text(s->type).number(s->nominal_rate_hz);
    out.packer.numbers(s->time_s, n).count(s->channel_count);
    for (std::size_t c = 0; c < s->channel_count; ++c)
      out.packer.text(s->labels[c]).text(s->units[c]);
    out.packer.count(channels);
    for (std::size_t c = 0; c < channels; ++c) out.packer.floats(s->channels[c], n);
    out.packer.count(s->event_count);
    for (std::size_t e = 0; e < s->event_count; ++e)
      out.packer.text(s->event_names[e]).number(s->event_times[e]);
  } catch (...) {
    out.failure = std::current_exception();
  }
}

// The streams as the plugin's libxdf reads them, packed (in the reading child).
std::string read_with_plugin(ReadFunction read, const std::string& path,
                             const std::string& source) {
  Collected collected;
  char error[512] = "";
  const int rc = read(path.c_str(), collect, &collected, error, sizeof error);
  if (collected.failure) std::rethrow_exception(collected.failure);
  if (rc == 1) io::fail_data(error, {source});
  if (rc != 0)
    throw io::Error(io::ExitCode::software, std::string("XDF plugin: ") + error, {source});
  return collected.packer.count(0).release();
}

std::vector<XdfStream> unpack(const std::string& bytes) {
  Unpacker u(bytes);
  std::vector<XdfStream> streams;
  while (u.count() == 1) {
    XdfStream& s = streams.emplace_back();
    s.name = u.text();
    s.type = u.text();
    s.nominal_rate_hz = u.number();
    s.time_s = u.numbers();
    const std::size_t count = u.count();
    s.labels.resize(count);
    s.units.resize(count);
    for (std::size_t c = 0; c < count; ++c) {
      s.labels[c] = u.text();
      s.units[c] = u.text();
    }
    s.channels.resize(u.count());
    for (std::vector<double>& channel : s.channels) channel = u.floats();
    s.events.resize(u.count());
    for (auto& [time_s, label] : s.events) {
      label = u.text();
      time_s = u.number();
    }
  }
  return streams;
}

// A file of its own in the temporary folder, removed with this object.
struct TemporaryCopy {
  std::string path;
  TemporaryCopy(const std::string& bytes, const std::string& source) {
    std::string name = (fs::temp_directory_path() / "saferoute-xdf.XXXXXX").string();
    const int fd = ::mkstemp(name.data());
    if (fd < 0) throw io::Error(io::ExitCode::io, "cannot create a temporary copy", {source});
    ::close(fd);  // created, private to this user; written through a stream
    std::ofstream out(name, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {  // the destructor does not run for an object never constructed
      ::unlink(name.c_str());
      throw io::Error(io::ExitCode::io, "cannot write a temporary copy", {source});
    }
    path = name;
  }
  ~TemporaryCopy() {
    if (!path.empty()) ::unlink(path.c_str());
  }
  TemporaryCopy(const TemporaryCopy&) = delete;
  TemporaryCopy& operator=(const TemporaryCopy&) = delete;
};

// The streams that hold no samples (libxdf's clock synchronisation dies on them), each
// named in a warning; Error(data) when no stream holds any.
std::vector<std::uint32_t> empty_streams(const XdfLayout& layout, const std::string& source) {
  std::vector<std::uint32_t> empty;
  for (const auto& [id, stream] : layout.streams) {
    if (stream.samples > 0) continue;
    empty.push_back(id);
    io::warn(source + ": stream " + std::to_string(id) +
             (stream.name.empty() ? "" : " (" + stream.name + ")") + " holds no samples: left out");
  }
  if (empty.size() == layout.streams.size()) io::fail_data("no stream holds samples", {source});
  return empty;
}

}  // namespace

std::vector<XdfStream> read_xdf(const std::string& path) {
  // libxdf keeps global state: one file at a time.
  static std::mutex library;
  const std::lock_guard<std::mutex> one_at_a_time(library);
  const std::string source = io::display_name(path);
  // Checked by our own reader first; libxdf reads a copy when it needs one: without the
  // streams it cannot take, inflated, or from a pipe.
  const std::string bytes = io::read_text(path);
  const XdfLayout layout = scan_xdf(bytes, source);
  const std::vector<std::uint32_t> empty = empty_streams(layout, source);
  std::error_code ec;
  if (layout.unknown_chunks > 0)
    io::warn(source + ": " + io::count_of(layout.unknown_chunks, "chunk") +
             " of a tag XDF does not define: left out");
  const bool trimmed = !empty.empty() || layout.unknown_chunks > 0;
  const bool as_is = !trimmed && io::file_exists(path) && fs::file_size(path, ec) == bytes.size();
  std::optional<TemporaryCopy> copy;
  if (!as_is) copy.emplace(trimmed ? without_streams(bytes, layout, empty) : bytes, source);
  const std::string readable = as_is ? path : copy->path;
  const ReadFunction read = plugin_reader();  // loaded here: no dlopen in the child
  const std::string reply =
      run_isolated([&] { return read_with_plugin(read, readable, source); }, source, "libxdf");
  return unpack(reply);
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
