// Messages for people go to stderr, prefixed with the tool's name ("vr-simulate: ...").
// stdout carries data only.
//
// A Logger holds what a run's messages depend on: the tool's name, quiet mode, the tool's
// spellings of the options the library names, the warnings already printed. The tool runner
// (cli::run_tool) owns one for the tool's run and installs it with a Logger::Scope; info(),
// warn() and error() write through the installed one, or, outside any scope (unit tests), a
// logger named "saferoute".
#pragma once

#include <iosfwd>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <string_view>

namespace saferoute::io {

using Spellings = std::map<std::string, std::string, std::less<>>;

class Logger {
 public:
  explicit Logger(std::string program, Spellings spellings = {});
  Logger(const Logger&) = delete;
  Logger& operator=(const Logger&) = delete;

  const std::string& program() const { return program_; }
  // Quiet mode silences info(), and repeats of a warn() (each warning is printed once); never
  // error().
  void set_quiet(bool quiet) { quiet_ = quiet; }
  void set_spellings(Spellings spellings) { spellings_ = std::move(spellings); }
  std::string spelled(std::string_view message) const;

  void info(std::string_view message);
  void warn(std::string_view message);
  void error(std::string_view message);

  // Installs a logger for its lifetime (scopes nest; the previous one comes back).
  class Scope {
   public:
    explicit Scope(Logger& logger);
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    Logger* previous_;
  };

 private:
  void emit(std::string_view prefix, std::string_view message);

  std::string program_;
  Spellings spellings_;
  bool quiet_ = false;
  std::mutex mutex_;  // messages may come from worker threads (a batch, a fit's starts)
  std::set<std::string, std::less<>> warned_;
};

// The installed logger.
Logger& logger();

// The library names no command-line flag: where a message tells the user which setting to
// change, it writes option("sc-unit"), an option reference that every message printed here shows
// as the running tool's spelling of it: the one in the logger's spellings for the key
// (feature-extract's sampling rate is its phasic rate), else two dashes and the key.
std::string option(std::string_view key);
// `message` with every option reference replaced by the installed logger's spelling.
std::string spelled(std::string_view message);

void info(std::string_view message);
void warn(std::string_view message);
void error(std::string_view message);

}  // namespace saferoute::io
