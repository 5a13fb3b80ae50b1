#include "io/log.hpp"

#include <iostream>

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
void warn(std::string_view message) {
  emit("warning: ", message);
}
void error(std::string_view message) {
  emit("", message);
}

}  // namespace saferoute::io
