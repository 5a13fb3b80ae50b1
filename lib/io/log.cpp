#include "io/log.hpp"

#include <iostream>
#include <mutex>
#include <set>

namespace saferoute::io {
namespace {
std::string g_program = "saferoute";
bool g_quiet = false;

void emit(std::string_view prefix, std::string_view message) {
  std::cerr << g_program << ": " << prefix << message << '\n';
}
}  // namespace

void set_program_name(std::string_view name) {
  g_program = std::string(name);
}
const std::string& program_name() {
  return g_program;
}
void set_quiet(bool quiet) {
  g_quiet = quiet;
}

void info(std::string_view message) {
  if (!g_quiet) emit("", message);
}
// With --quiet a warning is printed once however often it recurs (a fit over many starts,
// a batch over many recordings); without it, every time, where it happened.
void warn(std::string_view message) {
  if (g_quiet) {
    static std::mutex mutex;
    static std::set<std::string, std::less<>> printed;
    const std::lock_guard<std::mutex> lock(mutex);
    if (!printed.emplace(message).second) return;
  }
  emit("warning: ", message);
}
void error(std::string_view message) {
  emit("", message);
}

}  // namespace saferoute::io
