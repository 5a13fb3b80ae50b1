// Output files: atomic where the target is a regular file, direct where it is a device, a
// FIFO or a descriptor (/dev/stdout), and a run's outputs committed together. "-" is stdout.
#pragma once

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace saferoute::io {

// Where the bytes written to an output path end up, after following symbolic links.
struct OutputTarget {
  enum class Kind {
    standard_output,  // "-"
    descriptor,       // /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: written to fd N
    direct,           // an existing character or block device, FIFO or socket: opened and written
    replaced,         // a regular file, or none yet: a temporary beside it, renamed over it
  };
  Kind kind = Kind::standard_output;
  std::string path;  // the link's final target (direct, replaced); the path as given otherwise
  int descriptor = -1;
};

// Follows `path`'s symbolic links (at most 40) to what a write would reach. Error(io) for a
// folder or a loop of links.
OutputTarget resolve_output(const std::string& path);

// A run's outputs, committed together: each output bound for a regular file is written into
// a temporary file beside it as it is added; commit() then writes the direct ones (stdout, a
// device, a FIFO), every write and the close checked, and renames the temporaries into
// place. An error before the renames leaves no file of the set behind (an older file stays
// untouched); the destructor removes the temporaries of a set never committed. A replaced
// file keeps its permissions. The
// temporaries are not fsynced, as GDAL's and htslib's outputs are not: the rename is
// atomic, and durability across a power cut is left to the file system (a sync cost 1 to
// 2 ms a file, more than eda-preprocess's whole output takes to write).
class OutputSet {
 public:
  OutputSet();
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  void add_text(const std::string& path, std::string content);
  // `write` generates the output block by block: into the temporary file now, or for a
  // direct target during commit() (so what it reads must live until then).
  void add_generated(const std::string& path, std::function<void(std::ostream&)> write);
  void commit();

 private:
  struct Pending;
  void add(const std::string& path, std::function<void(std::ostream&)> write, std::string content);
  std::vector<std::unique_ptr<Pending>> pending_;
};

// One output, committed at once (an OutputSet of one).
void write_text(const std::string& path, const std::string& content);
void write_generated(const std::string& path, const std::function<void(std::ostream&)>& write);

// The output of a live tool: `write` writes rows as they come; to stdout ("-") they go out
// at once, to a file they are collected and written at the end (write_text), so that a run
// stopped early leaves nothing behind.
void write_streamed(const std::string& path, const std::function<void(std::ostream&)>& write);

// Error(io) naming `path` unless an output there could be written: its folder exists and is
// writable (a regular file or a new one), or the device or FIFO is writable. Called for
// every output before a run's work starts, so that a missing folder fails at once.
void check_writable(const std::string& path);

// A file named on the command line: the option that named it (or the positional's name)
// and its path.
struct NamedFile {
  std::string option;
  std::string path;
};

// Error(usage) when an output would land on an input or on another output: the same
// regular file after links and ".." (device and inode where it exists, so hard links count
// too), or the same new path. Devices, FIFOs and descriptors are not files that can be
// overwritten and are left out; "-" too (cli::check_files refuses two outputs to stdout).
void check_no_overlap(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs);

}  // namespace saferoute::io
