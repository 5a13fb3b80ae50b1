// A foreign reader run in a child process, so that a library that crashes on a file takes
// the child down and not the tool. libbiosig guesses a file's format from strings anywhere
// in its first block (an EDF whose transducer field says "ALPHA-TRACE-MEDICAL" is opened
// as that format and crashes in fread), and libxdf trusts whatever it parses: no check of
// ours can foresee every such path, so each file is read in a fork.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace saferoute::formats {

// Runs `work` in a forked child and returns the bytes it returned. An io::Error thrown by
// `work` is passed back and rethrown here (its code, location and message); a child that
// dies (a signal, a sanitizer's report, an exit without a result) is Error(data) naming
// `source` and `library`. The library must already be loaded (no dlopen after a fork);
// the child's stdout goes to stderr, so that nothing it prints mixes with the data.
std::string run_isolated(const std::function<std::string()>& work, const std::string& source,
                         const std::string& library);

// The bytes a child sends back: numbers, strings and arrays of doubles, in order.
class Packer {
 public:
  Packer& number(double value);
  Packer& count(std::uint64_t value);
  Packer& text(std::string_view value);
  Packer& numbers(const std::vector<double>& values);
  Packer& numbers(const double* values, std::size_t count);
  // Single-precision values, as a library stores them: half the bytes of doubles.
  Packer& floats(const float* values, std::size_t count);
  // Room for `bytes` more, so that a large reply is not copied as it grows.
  void reserve(std::size_t bytes) { bytes_.reserve(bytes_.size() + bytes); }
  // The bytes written so far; the packer is empty after.
  std::string release() { return std::move(bytes_); }

 private:
  Packer& array(const void* values, std::size_t count, std::size_t width);
  std::string bytes_;
};

// Reads what a Packer wrote, in the same order; Error(software) if it runs out.
class Unpacker {
 public:
  // `bytes` must outlive the unpacker.
  explicit Unpacker(std::string_view bytes) : bytes_(bytes) {}
  double number();
  std::uint64_t count();
  std::string text();
  std::vector<double> numbers();
  std::vector<double> floats();  // what Packer::floats wrote, as doubles

 private:
  void take(void* out, std::size_t size);
  std::uint64_t length(std::size_t width);  // a count, checked against the bytes left
  std::string_view bytes_;
};

}  // namespace saferoute::formats
