#include "formats/isolated.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>

#include "io/error.hpp"

namespace saferoute::formats {
namespace {

// What the child's reply starts with.
constexpr char kResult = 'R', kError = 'E';

bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t wrote = ::write(fd, bytes.data(), bytes.size());
    if (wrote < 0 && errno == EINTR) continue;
    if (wrote <= 0) return false;
    bytes.remove_prefix(static_cast<std::size_t>(wrote));
  }
  return true;
}

std::string read_all(int fd) {
  std::string out;
  char block[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, block, sizeof block);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return out;
    out.append(block, static_cast<std::size_t>(got));
  }
}

// Set by the sanitizers' runtime (the fuzzers install one that saves the input as a crash),
// absent from other builds.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

// The child: `work`'s result or its io::Error, down the pipe; never returns. A library that
// dies here is the parent's to report: the default action for the deadly signals, and no
// sanitizer's death callback (a fuzzer's would record the child's death as its own crash).
[[noreturn]] void child(int fd, const std::function<std::string()>& work) {
  for (const int deadly : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(deadly, SIG_DFL);
  if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(nullptr);
  ::dup2(STDERR_FILENO, STDOUT_FILENO);
  std::string reply;
  try {
    reply = kResult + work();
  } catch (const io::Error& e) {
    Packer p;
    p.count(static_cast<std::uint64_t>(e.code())).text(e.where().file);
    p.count(e.where().line).count(e.where().column).text(e.message());
    reply = kError + p.release();
  } catch (...) {
    ::_exit(3);
  }
  ::_exit(write_all(fd, reply) ? 0 : 4);
}

std::string describe(int status) {
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "signal " + std::to_string(WTERMSIG(status)) + (name ? std::string(", ") + name : "");
  }
  return "exit status " + std::to_string(WEXITSTATUS(status));
}

}  // namespace

std::string run_isolated(const std::function<std::string()>& work, const std::string& source,
                         const std::string& library) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0)
    throw io::Error(io::ExitCode::software, std::string("pipe: ") + std::strerror(errno), {source});
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw io::Error(io::ExitCode::software, std::string("fork: ") + std::strerror(errno), {source});
  }
  if (pid == 0) {
    ::close(pipe_fds[0]);
    child(pipe_fds[1], work);
  }
  ::close(pipe_fds[1]);
  const std::string reply = read_all(pipe_fds[0]);
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || reply.empty()) {
    io::fail_data(library + " failed on the file (" + describe(status) +
                      "): it is damaged, or in a form " + library + " misreads",
                  {source});
  }
  if (reply.front() == kResult) return reply.substr(1);
  Unpacker u(std::string_view(reply).substr(1));
  const auto code = static_cast<io::ExitCode>(u.count());
  io::Location where{u.text(), 0, 0};
  where.line = u.count();
  where.column = u.count();
  throw io::Error(code, u.text(), where);
}

Packer& Packer::number(double value) {
  bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  return *this;
}

Packer& Packer::count(std::uint64_t value) {
  bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
  return *this;
}

Packer& Packer::text(std::string_view value) {
  count(value.size());
  bytes_.append(value);
  return *this;
}

Packer& Packer::numbers(const std::vector<double>& values) {
  return numbers(values.data(), values.size());
}

Packer& Packer::numbers(const double* values, std::size_t n) {
  return array(values, n, sizeof(double));
}

Packer& Packer::floats(const float* values, std::size_t n) {
  return array(values, n, sizeof(float));
}

Packer& Packer::array(const void* values, std::size_t n, std::size_t width) {
  count(n);
  if (n > 0) bytes_.append(static_cast<const char*>(values), n * width);
  return *this;
}

namespace {
[[noreturn]] void ran_short() {
  throw io::Error(io::ExitCode::software, "a reply from a reading process ran short");
}
}  // namespace

void Unpacker::take(void* out, std::size_t size) {
  if (size == 0) return;  // an empty array's data() may be null, which memcpy must not see
  if (bytes_.size() < size) ran_short();
  std::memcpy(out, bytes_.data(), size);
  bytes_.remove_prefix(size);
}

std::uint64_t Unpacker::length(std::size_t width) {
  const std::uint64_t n = count();
  if (bytes_.size() / width < n) ran_short();
  return n;
}

double Unpacker::number() {
  double value = 0.0;
  take(&value, sizeof value);
  return value;
}

std::uint64_t Unpacker::count() {
  std::uint64_t value = 0;
  take(&value, sizeof value);
  return value;
}

std::string Unpacker::text() {
  std::string out(length(1), '\0');
  take(out.data(), out.size());
  return out;
}

std::vector<double> Unpacker::floats() {
  std::vector<float> stored(length(sizeof(float)));
  take(stored.data(), stored.size() * sizeof(float));
  return {stored.begin(), stored.end()};
}

std::vector<double> Unpacker::numbers() {
  std::vector<double> out(length(sizeof(double)));
  take(out.data(), out.size() * sizeof(double));
  return out;
}

}  // namespace saferoute::formats
