#include "io/file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "io/error.hpp"

namespace saferoute::io {
namespace fs = std::filesystem;

std::string display_name(const std::string& path, bool output) {
  if (path == "-") return output ? "<stdout>" : "<stdin>";
  return path;
}

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    if (std::cin.bad()) throw Error(ExitCode::io, "cannot read", {"<stdin>"});
    return buffer.str();
  }
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ExitCode::no_input, "no such file", {path});
  if (fs::is_directory(path, ec)) throw Error(ExitCode::no_input, "is a directory", {path});
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(ExitCode::no_input, std::string("cannot open: ") + std::strerror(errno), {path});
  }
  std::string content{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw Error(ExitCode::io, "read failed", {path});
  return content;
}

namespace {

void write_stdout(const std::string& content) {
  std::cout.write(content.data(), static_cast<std::streamsize>(content.size()));
  std::cout.flush();
  if (!std::cout) throw Error(ExitCode::io, "write failed", {"<stdout>"});
}

// A temporary name beside the target, so that rename() stays within one file system.
std::string temporary_name(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

}  // namespace

void write_text(const std::string& path, const std::string& content) {
  if (path == "-") return write_stdout(content);
  const std::string tmp = temporary_name(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(ExitCode::io, std::string("cannot create: ") + std::strerror(errno), {path});
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!(written && flushed && closed)) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(ExitCode::io, "write failed: " + why, {path});
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(ExitCode::io, "cannot rename into place: " + why, {path});
  }
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return path != "-" && fs::is_regular_file(path, ec);
}

}  // namespace saferoute::io
