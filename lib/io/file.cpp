#include "io/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <sstream>

#include <libdeflate.h>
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

// By zlib, chunk by chunk: its errors tell truncated data from damaged data.
std::string inflate_checked(const std::string& data, const std::string& source) {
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

// By libdeflate, whole-buffer, at twice zlib's speed (a 20 MB CSV: 0.085 s of a 0.23 s
// read with zlib): each member into a buffer of its trailer's stated size, grown when that
// understates it. Nothing for data it cannot inflate: inflate_checked says why.
std::optional<std::string> inflate_fast(const std::string& data) {
  struct Decompressor {
    libdeflate_decompressor* d = libdeflate_alloc_decompressor();
    ~Decompressor() { libdeflate_free_decompressor(d); }
  } inflater;
  if (inflater.d == nullptr) return std::nullopt;
  std::string out;
  std::size_t in = 0;
  while (in < data.size()) {
    const std::size_t left = data.size() - in;
    // The last member's trailer holds its size mod 2^32; for the others, a guess.
    std::uint32_t stated = 0;
    if (left >= 18) std::memcpy(&stated, data.data() + data.size() - 4, 4);  // little-endian
    std::size_t room = std::max<std::size_t>(4 * left, stated);
    for (;;) {
      if (out.size() + room > kMaxInflated) return std::nullopt;
      const std::size_t at = out.size();
      out.resize(at + room);
      std::size_t used = 0, written = 0;
      const libdeflate_result rc = libdeflate_gzip_decompress_ex(
          inflater.d, data.data() + in, left, out.data() + at, room, &used, &written);
      if (rc == LIBDEFLATE_INSUFFICIENT_SPACE) {
        out.resize(at);
        room *= 2;
        continue;
      }
      if (rc != LIBDEFLATE_SUCCESS || used == 0) return std::nullopt;
      out.resize(at + written);
      in += used;
      break;
    }
  }
  return out;
}

std::string gunzip(const std::string& data, const std::string& source) {
  std::optional<std::string> out = inflate_fast(data);
  return out ? std::move(*out) : inflate_checked(data, source);
}

bool gzipped(const std::string& data) {
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
         static_cast<unsigned char>(data[1]) == 0x8b;
}

// A terminal on stdin means no input was given: say so instead of waiting for typing.
void check_stdin_piped() {
  if (isatty(STDIN_FILENO) == 1) {
    throw Error(ExitCode::usage,
                "no input: standard input is a terminal; give an input file, or pipe the "
                "data in",
                {"<stdin>"});
  }
}

std::ifstream open_input(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ExitCode::no_input, "no such file", {path});
  if (fs::is_directory(path, ec)) throw Error(ExitCode::no_input, "is a directory", {path});
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(ExitCode::no_input, std::string("cannot open: ") + std::strerror(errno), {path});
  }
  return in;
}

// The largest input read whole, raw or inflated: far above any recording or document.
constexpr std::size_t kMaxInput = kMaxInflated;

// Everything `fd` gives until end of file, in one read of the size when it is a regular
// file (a character iterator took 0.1 s for 20 MB), else block by block: a pipe, a FIFO,
// <(...), /dev/stdin or a device has no size to ask for.
std::string read_descriptor(int fd, const std::string& source) {
  struct stat info {};
  std::string content;
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode)) {
    if (static_cast<std::uint64_t>(info.st_size) > kMaxInput)
      fail_data("larger than 4 GiB", {source});
    content.reserve(static_cast<std::size_t>(info.st_size));
  }
  constexpr std::size_t kBlock = std::size_t{1} << 16;
  for (;;) {
    ssize_t got = 0;
    if (content.size() == content.capacity()) {
      // Full (a regular file read whole): a small read tells its end from more data, so
      // that a file read in one go is not copied into a larger buffer for nothing.
      char probe[kBlock];
      got = ::read(fd, probe, sizeof probe);
      if (got > 0) content.append(probe, static_cast<std::size_t>(got));
    } else {
      const std::size_t at = content.size();
      content.resize(content.capacity());  // within the capacity: no reallocation
      got = ::read(fd, content.data() + at, content.size() - at);
      content.resize(at + static_cast<std::size_t>(std::max<ssize_t>(got, 0)));
    }
    if (got < 0 && errno == EINTR) continue;
    if (got < 0)
      throw Error(ExitCode::io, std::string("read failed: ") + std::strerror(errno), {source});
    if (got == 0) break;
    if (content.size() > kMaxInput) fail_data("larger than 4 GiB", {source});
  }
  return content;
}

}  // namespace

InputStream::InputStream(const std::string& path) : path_(path), stdin_(std::cin) {
  if (path == "-")
    check_stdin_piped();
  else
    file_ = open_input(path);
}

std::string read_text(const std::string& path) {
  std::string content;
  if (path == "-") {
    check_stdin_piped();
    content = read_descriptor(STDIN_FILENO, "<stdin>");
  } else {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw Error(ExitCode::no_input, "is a directory", {path});
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      if (errno == ENOENT) throw Error(ExitCode::no_input, "no such file", {path});
      throw Error(ExitCode::no_input, std::string("cannot open: ") + std::strerror(errno), {path});
    }
    try {
      content = read_descriptor(fd, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
  }
  if (gzipped(content)) return gunzip(content, display_name(path));
  return content;  // moved (a conditional expression would copy it)
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return path != "-" && fs::is_regular_file(path, ec);
}

}  // namespace saferoute::io
