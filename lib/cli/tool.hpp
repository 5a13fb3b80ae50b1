// One run wrapper for every saferoute tool: parse the command line, run the body, map
// every failure to a sysexits code and a "tool: file:line:col: what" message on stderr,
// and check that stdout was written completely.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "io/log.hpp"
#include "io/output.hpp"
#include "io/ranges.hpp"

namespace saferoute::cli {

// Runs `body` after `app` parsed argv. Returns the process exit code:
// 0 ok (also for --help), 64 usage, 65 bad data, 66 missing input, 74 I/O, 70 internal.
// `spellings`: the tool's own flag for a setting the library names by key (io::option),
// where it is not "--" and the key (feature-extract: {"rate", "--phasic-rate"}).
int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body,
             io::Spellings spellings = {});

// The files a run names: its inputs and its outputs (option, path; an empty path is an
// option not given). Before any work: a usage error when more than one output is stdout
// ("-", where their data would mix), when an output is an input or another output
// (io::check_no_overlap), and an I/O error when an output cannot be written
// (io::check_writable: its folder missing, say).
void check_files(const std::vector<io::NamedFile>& inputs,
                 const std::vector<io::NamedFile>& outputs);
// The files of a list option, each named by the option.
std::vector<io::NamedFile> named_files(const std::string& option,
                                       const std::vector<std::string>& paths);

// For a tool that reads a live stream: gives std::cin a buffer of its own, so that a reader
// can tell when the next row has not arrived yet (and only then flush its output):
// synchronised with stdio it reports none. Call first in main, before any I/O.
void use_own_stdin_buffer();

// Backs `bytes` (at most 16 MB) of the heap with memory now, in one call, and leaves them
// free for the run's allocations: on the virtual machines of `make bench` a page faulted in
// on first touch costs 8 us, one of a batch 0.5 us. Linux (5.14 and later) only; elsewhere
// and on failure it does nothing.
void prefault_heap(std::size_t bytes);

// Adds the options every tool has (--quiet, --version) and the help footer on exit codes.
// `footer` comes first in the footer: formats of inputs and outputs, examples.
void add_common_options(CLI::App& app, const std::string& footer = "");

// A validator whose description stays out of the option's type name in --help (the
// option's own description states the range, in words, with the unit).
CLI::Validator quiet(CLI::Validator validator);

// Validators of numeric options. Each says "not a number" (or "not an integer") for text,
// never accepts NaN or an infinity, and names the range when a value is outside it. Their
// descriptions stay out of --help: the option's own description states the range.
// A real number in one of the physical ranges of io/ranges.hpp.
CLI::Validator within(const io::Range& range);
// A real number from `lowest` to `highest`; with `exclusive_lowest`, above `lowest`.
CLI::Validator real(double lowest, double highest, bool exclusive_lowest = false);
// An integer from `lowest` to `highest` (so a seed of -1 is refused, not wrapped around).
CLI::Validator integer(long long lowest, long long highest);
// A random seed: an integer from 0 to 2^63 - 1.
CLI::Validator seed();

// A position "X,Y,Z" in metres as an option, each coordinate in io::range::position.
CLI::Option* add_position_option(CLI::App& app, const std::string& name, std::vector<double>& value,
                                 const std::string& description);

// An option that takes one of `choices` by name and sets `target` to its value: the help
// shows NAME:{the names}=the name of `target`'s value on entry, the default.
template <class T>
CLI::Option* add_choice_option(CLI::App& app, const std::string& name,
                               const std::string& description,
                               std::vector<std::pair<std::string, T>> choices, T& target) {
  std::vector<std::string> names;
  std::string default_name;
  for (const auto& [choice, value] : choices) {
    names.push_back(choice);
    if (value == target) default_name = choice;
  }
  return app
      .add_option_function<std::string>(
          name,
          [&target, choices](const std::string& chosen) {
            for (const auto& [choice, value] : choices)
              if (choice == chosen) target = value;
          },
          description)
      ->type_name("NAME")
      ->check(CLI::IsMember(names))
      ->default_str(default_name);
}

// A unit option (--time-unit, --sc-unit, ...): the name, the description (the units are
// appended), and each unit with its value in the project's unit; `factor` receives the
// chosen unit's value (the first unit is the default).
CLI::Option* add_unit_option(CLI::App& app, const std::string& name, const std::string& description,
                             const std::vector<std::pair<std::string, double>>& units,
                             double& factor);

// -o,--output FILE (default "-", shown): `description` says what is written; the tools write
// it atomically.
CLI::Option* add_output_option(CLI::App& app, std::string& output, const std::string& description);

// --threads N (0 to 1024, 0: all cores), with its default shown; the tools that have it
// give the same bytes for any count.
CLI::Option* add_threads_option(CLI::App& app, int& threads);

// The names of input files in output tables: each file's stem ("-": "stdin"). Error(usage)
// when two files would share a name (`what`: "models", "paths").
std::vector<std::string> stem_names(const std::vector<std::string>& files, const std::string& what);

}  // namespace saferoute::cli
