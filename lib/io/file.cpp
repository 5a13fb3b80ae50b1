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

#include <zlib.h>

#include "io/error.hpp"

namespace saferoute::io {
namespace fs = std::filesystem;

std::string display_name(const std::string& path, bool output) {
  if (path == "-") return output ? "<stdout>" : "<stdin>";
  return path;
}

namespace {

// Inflates gzip data (any number of members), at most kMaxInflated bytes: a recording
// compresses 5 to 20 times, so that bound is far above any real file and stops a bomb.
constexpr std::size_t kMaxInflated = std::size_t{4} << 30;
std::string gunzip(const std::string& data, const std::string& source) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw Error(ExitCode::software, "zlib failed", {source});
  std::string out;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  char chunk[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END || z.avail_in > 0) {
    if (rc == Z_STREAM_END) inflateReset(&z);  // the next member
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      inflateEnd(&z);
      fail_data(std::string("damaged gzip data (") + (z.msg ? z.msg : "zlib error") + ")",
                {source});
    }
    out.append(chunk, sizeof chunk - z.avail_out);
    if (out.size() > kMaxInflated) {
      inflateEnd(&z);
      fail_data("gzip data inflates beyond 4 GiB", {source});
    }
    if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) {
      inflateEnd(&z);
      fail_data("truncated gzip data", {source});
    }
  }
  inflateEnd(&z);
  return out;
}

bool gzipped(const std::string& data) {
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
         static_cast<unsigned char>(data[1]) == 0x8b;
}

}  // namespace

std::string read_text(const std::string& path) {
  if (path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    if (std::cin.bad()) throw Error(ExitCode::io, "cannot read", {"<stdin>"});
    return gzipped(buffer.str()) ? gunzip(buffer.str(), "<stdin>") : buffer.str();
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
  return gzipped(content) ? gunzip(content, path) : content;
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
