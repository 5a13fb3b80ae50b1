#include "formats/xdf.hpp"

#include <dlfcn.h>

#include <exception>
#include <filesystem>
#include <mutex>

#include "formats/xdf_plugin.h"
#include "io/error.hpp"
#include "io/file.hpp"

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

// The plugin's callback: copies the stream. Nothing may unwind through the plugin, so a
// failure is kept and rethrown once the plugin has returned.
struct Collected {
  std::vector<XdfStream> streams;
  std::exception_ptr failure;
};
void collect(void* context, const saferoute_xdf_stream* s) {
  auto& out = *static_cast<Collected*>(context);
  if (out.failure) return;
  try {
    XdfStream x{s->name, s->type, s->nominal_rate_hz, {}, {s->time_s, s->time_s + s->sample_count},
                {}};
    for (std::size_t c = 0; c < s->channel_count; ++c) {
      x.labels.emplace_back(s->labels[c]);
      if (s->channels != nullptr)
        x.channels.emplace_back(s->channels[c], s->channels[c] + s->sample_count);
    }
    out.streams.push_back(std::move(x));
  } catch (...) {
    out.failure = std::current_exception();
  }
}

}  // namespace

std::vector<XdfStream> read_xdf(const std::string& path) {
  // libxdf keeps global state: one file at a time.
  static std::mutex library;
  const std::lock_guard<std::mutex> one_at_a_time(library);
  const std::string source = io::display_name(path);
  if (!io::file_exists(path)) throw io::Error(io::ExitCode::no_input, "no such file", {source});
  const ReadFunction read = plugin_reader();
  Collected collected;
  char error[512] = "";
  const int rc = read(path.c_str(), collect, &collected, error, sizeof error);
  if (collected.failure) std::rethrow_exception(collected.failure);
  if (rc == 1) io::fail_data(error, {source});
  if (rc != 0)
    throw io::Error(io::ExitCode::software, std::string("XDF plugin: ") + error, {source});
  return std::move(collected.streams);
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
