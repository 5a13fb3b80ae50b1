#include "io/error.hpp"

namespace saferoute::io {

std::string format_location(const Location& where) {
  if (where.file.empty()) return {};
  std::string out = where.file;
  if (where.line > 0) {
    out.append(":").append(std::to_string(where.line));
    if (where.column > 0) out.append(":").append(std::to_string(where.column));
  }
  return out.append(": ");
}

Error::Error(ExitCode code, const std::string& message, Location where)
    : std::runtime_error(format_location(where) + message),
      code_(code),
      where_(std::move(where)),
      message_(message) {}

void fail_data(const std::string& message, Location where) {
  throw Error(ExitCode::data, message, std::move(where));
}

void fail_usage(const std::string& message) {
  throw Error(ExitCode::usage, message);
}

}  // namespace saferoute::io
