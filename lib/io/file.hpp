// Whole-file input and atomic output. "-" means stdin / stdout everywhere, so no tool
// has to think about it (as htslib's hopen does).
#pragma once

#include <fstream>
#include <functional>
#include <iosfwd>
#include <string>

namespace saferoute::io {

// The name used in messages: "<stdin>" / "<stdout>" for "-", else the path itself.
std::string display_name(const std::string& path, bool output = false);

// Reads a whole file (or stdin for "-"). Throws Error(no_input) if it does not exist or
// cannot be opened, Error(io) if reading fails.
std::string read_text(const std::string& path);

// A file (or stdin for "-") read as it arrives, line by line, for live input: the same
// checks as read_text (no such file, a folder, stdin a terminal), no gzip.
class InputStream {
 public:
  explicit InputStream(const std::string& path);
  std::istream& stream() { return path_ == "-" ? stdin_ : file_; }

 private:
  std::string path_;
  std::ifstream file_;
  std::istream& stdin_;
};

// The output of a live tool: `write` writes rows as they come; to stdout ("-") they go out
// at once, to a file they are collected and written atomically at the end (write_text), so
// that a run stopped early leaves nothing behind.
void write_streamed(const std::string& path, const std::function<void(std::ostream&)>& write);

// A large output that `write` generates block by block: straight into the temporary file
// that write_text would fill (atomic in the same way), never whole in memory; "-" writes
// to stdout and flushes.
void write_generated(const std::string& path, const std::function<void(std::ostream&)>& write);

// Writes `content` to `path` atomically: to a temporary file in the same folder, flushed
// and closed (not fsynced), then renamed over `path`. On failure nothing is left at `path` (an
// older file there stays untouched) and Error(io) is thrown. "-" writes to stdout and flushes.
void write_text(const std::string& path, const std::string& content);

// True if `path` names an existing regular file (never true for "-").
bool file_exists(const std::string& path);

}  // namespace saferoute::io
