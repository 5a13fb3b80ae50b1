// Whole-file and streamed input (output: io/output.hpp). "-" means stdin everywhere, so no
// tool has to think about it (as htslib's hopen does).
#pragma once

#include <fstream>
#include <functional>
#include <iosfwd>
#include <string>

namespace saferoute::io {

// The name used in messages: "<stdin>" / "<stdout>" for "-", else the path itself.
std::string display_name(const std::string& path, bool output = false);

// Reads a whole file (or stdin for "-"), gzip inflated, until its end: a named pipe,
// <(...), /dev/stdin or a device is read like a file. Throws Error(no_input) if it does not
// exist or cannot be opened, Error(io) if reading fails, Error(data) beyond 4 GiB.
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

// True if `path` names an existing regular file (never true for "-").
bool file_exists(const std::string& path);

}  // namespace saferoute::io
