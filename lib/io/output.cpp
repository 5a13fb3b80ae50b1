#include "io/output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <streambuf>

#include "io/error.hpp"
#include "io/file.hpp"

namespace saferoute::io {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail_io(const std::string& why, const std::string& path) {
  throw Error(ExitCode::io, why, {path});
}

std::string errno_text() {
  return std::strerror(errno);
}

// The descriptor a path names without being a file of its own: /dev/stdout and /dev/stderr,
// /dev/fd/N and /proc/{self,thread-self,PID}/fd/N. Opening such a path again would truncate
// what the shell set up (a file opened for appending, say), so the descriptor is written.
std::optional<int> descriptor_named(const std::string& path) {
  const std::string p = fs::path(path).lexically_normal().string();
  if (p == "/dev/stdout") return 1;
  if (p == "/dev/stderr") return 2;
  const std::string own = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (const std::string& prefix : {std::string("/dev/fd/"), std::string("/proc/self/fd/"),
                                    std::string("/proc/thread-self/fd/"), own}) {
    if (!p.starts_with(prefix) || p.size() == prefix.size()) continue;
    int fd = -1;
    const char* last = p.data() + p.size();
    const auto [end, ec] = std::from_chars(p.data() + prefix.size(), last, fd);
    if (ec == std::errc() && end == last) return fd;
  }
  return std::nullopt;
}

// A streambuf that writes to a file descriptor, every write checked: the first error's
// errno is kept and the stream fails.
class DescriptorBuffer : public std::streambuf {
 public:
  explicit DescriptorBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof buffer_); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* from = pbase();
    while (error_ == 0 && from < pptr()) {
      const ssize_t wrote = ::write(fd_, from, static_cast<std::size_t>(pptr() - from));
      if (wrote < 0 && errno == EINTR) continue;
      if (wrote <= 0) error_ = wrote < 0 ? errno : EIO;
      if (wrote > 0) from += wrote;
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return error_ == 0;
  }

  int fd_;
  int error_ = 0;
  char buffer_[1 << 16];
};

// Runs `write` on descriptor `fd`, then flushes; Error(io) naming `path` on any failure.
void write_to_descriptor(int fd, const std::string& path,
                         const std::function<void(std::ostream&)>& write) {
  DescriptorBuffer buffer(fd);
  std::ostream out(&buffer);
  write(out);
  out.flush();
  if (buffer.error() != 0)
    fail_io(std::string("write failed: ") + std::strerror(buffer.error()), path);
  if (!out) fail_io("write failed", path);
}

void write_to_stdout(const std::function<void(std::ostream&)>& write) {
  write(std::cout);
  std::cout.flush();
  if (!std::cout) fail_io("write failed", "<stdout>");
}

std::function<void(std::ostream&)> writer_of(const std::string& content) {
  return [&content](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  };
}

}  // namespace

OutputTarget resolve_output(const std::string& path) {
  if (path == "-") return {OutputTarget::Kind::standard_output, path, 1};
  fs::path p = path;
  constexpr int kMostLinks = 40;  // as the kernel's own limit
  for (int hop = 0; hop <= kMostLinks; ++hop) {
    if (const auto fd = descriptor_named(p.string()))
      return {OutputTarget::Kind::descriptor, path, *fd};
    struct stat info {};
    if (::lstat(p.c_str(), &info) != 0) return {OutputTarget::Kind::replaced, p.string(), -1};
    if (S_ISLNK(info.st_mode)) {
      std::error_code ec;
      const fs::path link = fs::read_symlink(p, ec);
      if (ec) fail_io("cannot read the symbolic link: " + ec.message(), path);
      p = link.is_absolute() ? link : p.parent_path() / link;
      continue;
    }
    if (S_ISDIR(info.st_mode)) fail_io("is a directory: give a file name", path);
    if (S_ISREG(info.st_mode)) return {OutputTarget::Kind::replaced, p.string(), -1};
    return {OutputTarget::Kind::direct, p.string(), -1};
  }
  fail_io("too many levels of symbolic links", path);
}

struct OutputSet::Pending {
  std::string path;  // as given, for messages
  OutputTarget target;
  std::string temporary;                     // replaced: the complete temporary file
  std::string content;                       // the others: what commit() writes
  std::function<void(std::ostream&)> write;  // ... or what generates it
};

OutputSet::OutputSet() = default;

OutputSet::~OutputSet() {
  for (const auto& p : pending_)
    if (!p->temporary.empty()) std::remove(p->temporary.c_str());
}

void OutputSet::add_generated(const std::string& path, std::function<void(std::ostream&)> write) {
  add(path, std::move(write), {});
}

void OutputSet::add_text(const std::string& path, std::string content) {
  add(path, {}, std::move(content));
}

void OutputSet::add(const std::string& path, std::function<void(std::ostream&)> write,
                    std::string content) {
  auto pending = std::make_unique<Pending>();
  pending->path = path;
  pending->target = resolve_output(path);
  if (pending->target.kind != OutputTarget::Kind::replaced) {
    pending->write = std::move(write);
    pending->content = std::move(content);
    pending_.push_back(std::move(pending));
    return;
  }
  // Beside the target, so that rename() stays within one file system.
  const std::string& target = pending->target.path;
  const std::string tmp =
      target + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(pending_.size());
  std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
  if (!f) fail_io("cannot create: " + errno_text(), path);
  pending->temporary = tmp;
  pending_.push_back(std::move(pending));  // the destructor removes it from here on
  // A file replaced keeps its permissions (a private 0600 file stays private).
  struct stat existing {};
  if (::stat(target.c_str(), &existing) == 0) ::chmod(tmp.c_str(), existing.st_mode & 07777);
  (write ? write : writer_of(content))(f);
  f.flush();
  f.close();
  if (f.fail()) fail_io("write failed: " + errno_text(), path);
}

void OutputSet::commit() {
  for (const auto& p : pending_) {
    const std::function<void(std::ostream&)> write = p->write ? p->write : writer_of(p->content);
    switch (p->target.kind) {
      case OutputTarget::Kind::standard_output:
        write_to_stdout(write);
        break;
      case OutputTarget::Kind::descriptor:
        std::cout.flush();  // what stdout already holds goes first
        write_to_descriptor(p->target.descriptor, p->path, write);
        break;
      case OutputTarget::Kind::direct: {
        const int fd = ::open(p->target.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
        if (fd < 0) fail_io("cannot open for writing: " + errno_text(), p->path);
        try {
          write_to_descriptor(fd, p->path, write);
        } catch (...) {
          ::close(fd);
          throw;
        }
        if (::close(fd) != 0) fail_io("write failed: " + errno_text(), p->path);
        break;
      }
      case OutputTarget::Kind::replaced:
        break;
    }
  }
  for (const auto& p : pending_) {
    if (p->temporary.empty()) continue;
    if (std::rename(p->temporary.c_str(), p->target.path.c_str()) != 0)
      fail_io("cannot rename into place: " + errno_text(), p->path);
    p->temporary.clear();
  }
  pending_.clear();
}

void write_text(const std::string& path, const std::string& content) {
  if (path == "-") return write_to_stdout(writer_of(content));
  OutputSet set;
  set.add_generated(path, writer_of(content));
  set.commit();
}

void write_generated(const std::string& path, const std::function<void(std::ostream&)>& write) {
  OutputSet set;
  set.add_generated(path, write);
  set.commit();
}

void write_streamed(const std::string& path, const std::function<void(std::ostream&)>& write) {
  if (path == "-") {
    write(std::cout);
    return;
  }
  // Collected until the end: an interrupted live run leaves no temporary file behind.
  std::ostringstream rows;
  write(rows);
  write_text(path, rows.str());
}

void check_writable(const std::string& path) {
  const OutputTarget target = resolve_output(path);
  if (target.kind == OutputTarget::Kind::direct) {
    if (::access(target.path.c_str(), W_OK) != 0) fail_io("cannot write: " + errno_text(), path);
    return;
  }
  if (target.kind != OutputTarget::Kind::replaced) return;
  fs::path folder = fs::path(target.path).parent_path();
  if (folder.empty()) folder = ".";
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) fail_io("no such folder: " + folder.string(), path);
  if (::access(folder.c_str(), W_OK) != 0)
    fail_io("cannot write into the folder " + folder.string() + ": " + errno_text(), path);
}

namespace {

// What makes two paths the same file to write: device and inode where it exists, else the
// absolute path with links and ".." resolved. Nothing for "-", devices, FIFOs, descriptors
// and folders: no run can overwrite those.
struct Identity {
  dev_t device = 0;
  ino_t inode = 0;
  std::string name;  // a file that does not exist yet
  auto operator<=>(const Identity&) const = default;
};

std::optional<Identity> identity_of(const std::string& path) {
  if (path.empty() || path == "-") return std::nullopt;
  OutputTarget target;
  try {
    target = resolve_output(path);
  } catch (const Error&) {
    return std::nullopt;  // a folder, a link loop: the read or write reports it
  }
  if (target.kind != OutputTarget::Kind::replaced) return std::nullopt;
  struct stat info {};
  if (::stat(target.path.c_str(), &info) == 0) return Identity{info.st_dev, info.st_ino, ""};
  std::error_code ec;
  const fs::path name = fs::weakly_canonical(fs::absolute(target.path, ec), ec);
  return Identity{0, 0, ec ? target.path : name.string()};
}

std::string named(const NamedFile& f) {
  return f.option + " " + f.path;
}

}  // namespace

void check_no_overlap(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs) {
  // Each path's identity once, in a map (a batch names thousands of files).
  std::map<Identity, const NamedFile*> read, written;
  for (const NamedFile& in : inputs)
    if (const std::optional<Identity> id = identity_of(in.path)) read.emplace(*id, &in);
  for (const NamedFile& out : outputs) {
    const std::optional<Identity> id = identity_of(out.path);
    if (!id) continue;
    if (const auto in = read.find(*id); in != read.end())
      fail_usage(named(out) + " would overwrite an input (" + named(*in->second) +
                 "): give the output another path");
    if (const auto [other, added] = written.emplace(*id, &out); !added)
      fail_usage(named(*other->second) + " and " + named(out) +
                 " are the same file: give each output its own path");
  }
}

}  // namespace saferoute::io
