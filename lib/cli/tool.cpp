#include "cli/tool.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <set>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/log.hpp"
#include "io/version.hpp"

#include <sys/mman.h>
#include <unistd.h>

namespace saferoute::cli {
namespace {

// The tools allocate and free the same large buffers over and over (the tau fit's
// evaluations, EM's blocks, a table's text). glibc gives freed memory back to the kernel at
// once (blocks over 128 KB, and more than 128 KB free at the top of a heap), and the next
// allocation faults it in again page by page: at about 8 us a fault on the virtual machines
// of `make bench`, that was a sixth of eda-preprocess's time on a 150 s recording. Freed
// memory is kept for reuse instead; blocks over 32 MB (glibc's largest threshold) are still
// mapped and unmapped on their own.
void keep_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kMapAbove = 32 << 20, kTrimAbove = 256 << 20;
  mallopt(M_MMAP_THRESHOLD, kMapAbove);
  mallopt(M_TRIM_THRESHOLD, kTrimAbove);
#endif
}

int code(io::ExitCode c) {
  return static_cast<int>(c);
}

// "" if `text` is a finite number from `lowest` to `highest` (above `lowest` if
// exclusive_lowest); otherwise why not, naming the range as `range_words`.
std::string real_failure(const std::string& text, double lowest, double highest,
                         bool exclusive_lowest, const std::string& range_words) {
  const std::string_view field(text);
  double value = 0.0;
  const char* first = field.data() + (field.starts_with('+') ? 1 : 0);
  const auto [end, ec] = std::from_chars(first, field.data() + field.size(), value);
  if (ec == std::errc::result_out_of_range) return text + " is outside " + range_words;
  if (field.empty() || ec != std::errc() || end != field.data() + field.size())
    return "not a number: '" + text + "'";
  if (!std::isfinite(value)) return "not a finite number: '" + text + "'";
  if (value < lowest || value > highest || (exclusive_lowest && value == lowest))
    return text + " is outside " + range_words;
  return "";
}

// The first argument that looks like an option (a dash and a letter, or two dashes) but is
// none of the app's, or "": CLI11 checks required options before unknown ones, so that
// `--phasc X` would be reported as a missing --phasic.
std::string unknown_option(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view word(argv[i]);
    if (word == "--") break;  // the rest are positional
    const bool long_form = word.starts_with("--") && word.size() > 2;
    const bool short_form = !long_form && word.size() == 2 && word[0] == '-' &&
                            std::isalpha(static_cast<unsigned char>(word[1]));
    if (!long_form && !short_form) continue;
    const std::string name(word.substr(0, word.find('=')));
    if (app.get_option_no_throw(name) == nullptr && name != "--help" && name != "-h") return name;
  }
  return "";
}

// CLI11's help without its bookkeeping: the type and default, "..." for a list and
// REQUIRED, but not "x 2" for a pair (the type name says FROM,TO) nor the options an option
// needs or excludes (the descriptions say it in words).
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    if (!opt->get_option_text().empty()) return " " + opt->get_option_text();
    if (opt->get_type_size() == 0) return "";
    std::string out;
    if (!opt->get_type_name().empty()) out += " " + get_label(opt->get_type_name());
    if (!opt->get_default_str().empty()) out += "=" + opt->get_default_str();
    if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) out += " ...";
    if (opt->get_required()) out += " " + get_label("REQUIRED");
    return out;
  }
};

int parse_failure(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) {  // --help, --version: print to stdout, succeed
    app.exit(e);
    return 0;
  }
  io::error(std::string(e.what()) + " (see --help)");
  return code(io::ExitCode::usage);
}
}  // namespace

void prefault_heap(std::size_t bytes) {
#if defined(__GLIBC__) && defined(MADV_POPULATE_WRITE)
  keep_freed_memory();  // else the block is mapped on its own, and unmapped when freed
  constexpr std::size_t kMost = std::size_t{16} << 20;  // under keep_freed_memory's 32 MB
  bytes = std::min(bytes, kMost);
  if (bytes == 0) return;
  // Freed, the block stays at the top of the heap (keep_freed_memory), where the next
  // allocations are made.
  void* block = std::malloc(bytes);
  if (block == nullptr) return;
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto start = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t from = (start + page - 1) / page * page, to = (start + bytes) / page * page;
  if (to > from) madvise(reinterpret_cast<void*>(from), to - from, MADV_POPULATE_WRITE);
  std::free(block);
#else
  (void)bytes;
#endif
}

void check_files(const std::vector<io::NamedFile>& inputs,
                 const std::vector<io::NamedFile>& outputs) {
  std::vector<io::NamedFile> given;
  std::vector<std::string> to_stdout;
  for (const io::NamedFile& o : outputs) {
    if (o.path.empty()) continue;
    given.push_back(o);
    if (o.path == "-") to_stdout.push_back(o.option);
  }
  if (to_stdout.size() >= 2) {
    std::string names = to_stdout[0];
    for (std::size_t i = 1; i < to_stdout.size(); ++i)
      names += (i + 1 == to_stdout.size() ? " and " : ", ") + to_stdout[i];
    const bool two = to_stdout.size() == 2;
    throw io::Error(io::ExitCode::usage,
                    names + (two ? " both" : " all") +
                        " write to stdout (-), where their data would mix: give " +
                        (two ? "one" : "all but one") + " of them a file");
  }
  io::check_no_overlap(inputs, given);
  for (const io::NamedFile& o : given) io::check_writable(o.path);
}

std::vector<io::NamedFile> named_files(const std::string& option,
                                       const std::vector<std::string>& paths) {
  std::vector<io::NamedFile> files;
  for (const std::string& path : paths) files.push_back({option, path});
  return files;
}

void use_own_stdin_buffer() {
  std::ios::sync_with_stdio(false);
}

void add_common_options(CLI::App& app, const std::string& footer) {
  app.add_flag_callback(
      "-q,--quiet", [] { io::logger().set_quiet(true); },
      "Print no progress messages on stderr, and each warning once (warnings still show)");
  app.set_version_flag("--version",
                       app.get_name() + " saferoute " + kVersion + " (" + kCommit + ")");
  app.formatter(std::make_shared<HelpFormatter>());
  app.get_formatter()->column_width(28);
  app.footer(footer + (footer.empty() ? "" : "\n\n") +
             "Exit status: 0 success, 64 usage error, 65 bad input data, 66 input missing,\n"
             "74 read/write error, 70 internal error. Messages go to stderr as\n"
             "'" +
             app.get_name() + ": file:line:column: what'; stdout carries data only.");
}

CLI::Validator quiet(CLI::Validator validator) {
  validator.description("");
  return validator;
}

CLI::Validator within(const io::Range& range) {
  return CLI::Validator(
      [range](std::string& text) {
        return real_failure(text, range.lowest, range.highest, false, "the " + range.describe());
      },
      "");
}

CLI::Validator real(double lowest, double highest, bool exclusive_lowest) {
  const std::string interval = (exclusive_lowest ? "(" : "[") + io::format_general(lowest, 6) +
                               ", " + io::format_general(highest, 6) + "]";
  return CLI::Validator(
      [=](std::string& text) {
        return real_failure(text, lowest, highest, exclusive_lowest, interval);
      },
      "");
}

CLI::Validator integer(long long lowest, long long highest) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long long value = 0;
        const char* last = text.data() + text.size();
        const auto [end, ec] = std::from_chars(text.data(), last, value);
        if (text.empty() || ec == std::errc::invalid_argument || end != last)
          return "not an integer: '" + text + "'";
        if (ec == std::errc::result_out_of_range || value < lowest || value > highest) {
          return text + " is outside " + std::to_string(lowest) + " to " + std::to_string(highest);
        }
        return "";
      },
      "");
}

CLI::Validator seed() {
  return integer(0, std::numeric_limits<long long>::max());
}

CLI::Option* add_position_option(CLI::App& app, const std::string& name, std::vector<double>& value,
                                 const std::string& description) {
  return app.add_option(name, value, description)
      ->expected(3)
      ->delimiter(',')
      ->option_text("X,Y,Z")
      ->check(within(io::range::position));
}

int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body,
             io::Spellings spellings) {
  keep_freed_memory();
  // The run's messages: named after the tool, quiet once --quiet is parsed.
  io::Logger logger(app.get_name(), std::move(spellings));
  const io::Logger::Scope installed(logger);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() != 0) {
      if (const std::string name = unknown_option(app, argc, argv); !name.empty()) {
        io::error("unknown option " + name + " (see --help)");
        return code(io::ExitCode::usage);
      }
    }
    return parse_failure(app, e);
  }
  try {
    body();
    std::cout.flush();
    if (!std::cout) throw io::Error(io::ExitCode::io, "write failed", {"<stdout>"});
    return 0;
  } catch (const io::Error& e) {
    io::error(e.what());
    return code(e.code());
  } catch (const std::bad_alloc&) {
    io::error("out of memory");
    return code(io::ExitCode::software);
  } catch (const std::exception& e) {
    io::error(std::string("internal error: ") + e.what());
    return code(io::ExitCode::software);
  }
}

CLI::Option* add_unit_option(CLI::App& app, const std::string& name, const std::string& description,
                             const std::vector<std::pair<std::string, double>>& units,
                             double& factor) {
  std::vector<std::string> names;
  for (const auto& u : units) names.push_back(u.first);
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  factor = units.front().second;
  return app
      .add_option_function<std::string>(
          name,
          [&factor, units](const std::string& chosen) {
            for (const auto& u : units)
              if (u.first == chosen) factor = u.second;
          },
          description + ": " + list + " (default " + names.front() + ")")
      ->type_name("UNIT")
      ->check(quiet(CLI::IsMember(names)));
}

CLI::Option* add_output_option(CLI::App& app, std::string& output, const std::string& description) {
  return app.add_option("-o,--output", output, description)
      ->type_name("FILE")
      ->capture_default_str();
}

CLI::Option* add_threads_option(CLI::App& app, int& threads) {
  return app
      .add_option("--threads", threads,
                  "Threads, 0 to 1024 (0: all cores); results do not depend on it")
      ->type_name("N")
      ->check(integer(0, 1024))
      ->capture_default_str();
}

std::vector<std::string> stem_names(const std::vector<std::string>& files,
                                    const std::string& what) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const std::string& file : files) {
    std::string name = file == "-" ? "stdin" : std::filesystem::path(file).stem().string();
    if (!seen.insert(name).second)
      io::fail_usage("two " + what + " named '" + name + "': give the files different names");
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace saferoute::cli
