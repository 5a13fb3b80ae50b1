#include "io/log.hpp"

#include <iostream>
#include <mutex>
#include <set>

namespace saferoute::io {
namespace {
std::string g_program = "saferoute";
bool g_quiet = false;
std::map<std::string, std::string, std::less<>> g_spellings;
// An option reference is the key between two control characters that no message holds.
constexpr char kOpen = '\x01', kClose = '\x02';

void emit(std::string_view prefix, std::string_view message) {
  std::cerr << g_program << ": " << prefix << spelled(message) << '\n';
}
}  // namespace

std::string option(std::string_view key) {
  return std::string(1, kOpen) + std::string(key) + kClose;
}

void set_option_spellings(std::map<std::string, std::string, std::less<>> spellings) {
  g_spellings = std::move(spellings);
}

std::string spelled(std::string_view message) {
  std::string out;
  for (std::size_t at = 0; at < message.size();) {
    const std::size_t open = message.find(kOpen, at);
    const std::size_t close = open == std::string_view::npos ? open : message.find(kClose, open);
    if (close == std::string_view::npos) {
      out += message.substr(at);
      break;
    }
    out += message.substr(at, open - at);
    const std::string_view key = message.substr(open + 1, close - open - 1);
    const auto it = g_spellings.find(key);
    out += it != g_spellings.end() ? it->second : "--" + std::string(key);
    at = close + 1;
  }
  return out;
}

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
// In quiet mode a warning is printed once however often it recurs (a fit over many starts,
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
