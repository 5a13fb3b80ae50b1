#include "io/log.hpp"

#include <iostream>

namespace saferoute::io {
namespace {
// An option reference is the key between two control characters that no message holds.
constexpr char kOpen = '\x01', kClose = '\x02';

Logger& fallback_logger() {
  static Logger fallback("saferoute");
  return fallback;
}
Logger* g_installed = nullptr;  // set by Logger::Scope only
}  // namespace

Logger::Logger(std::string program, Spellings spellings)
    : program_(std::move(program)), spellings_(std::move(spellings)) {}

std::string Logger::spelled(std::string_view message) const {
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
    const auto it = spellings_.find(key);
    out += it != spellings_.end() ? it->second : "--" + std::string(key);
    at = close + 1;
  }
  return out;
}

void Logger::emit(std::string_view prefix, std::string_view message) {
  // One write per message, so that lines from worker threads do not interleave.
  std::cerr << (program_ + ": " + std::string(prefix) + spelled(message) + '\n');
}

void Logger::info(std::string_view message) {
  if (!quiet_) emit("", message);
}
// In quiet mode a warning is printed once however often it recurs (a fit over many starts,
// a batch over many recordings); without it, every time, where it happened.
void Logger::warn(std::string_view message) {
  if (quiet_) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!warned_.emplace(message).second) return;
  }
  emit("warning: ", message);
}
void Logger::error(std::string_view message) {
  emit("", message);
}

Logger::Scope::Scope(Logger& logger) : previous_(g_installed) {
  g_installed = &logger;
}
Logger::Scope::~Scope() {
  g_installed = previous_;
}

Logger& logger() {
  return g_installed != nullptr ? *g_installed : fallback_logger();
}

std::string option(std::string_view key) {
  return std::string(1, kOpen) + std::string(key) + kClose;
}
std::string spelled(std::string_view message) {
  return logger().spelled(message);
}
void info(std::string_view message) {
  logger().info(message);
}
void warn(std::string_view message) {
  logger().warn(message);
}
void error(std::string_view message) {
  logger().error(message);
}

}  // namespace saferoute::io
