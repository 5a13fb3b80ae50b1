#include "cli/tool.hpp"

#include <exception>
#include <iostream>
#include <new>

#include "io/error.hpp"
#include "io/log.hpp"
#include "io/version.hpp"

namespace saferoute::cli {
namespace {
bool g_quiet = false;

int code(io::ExitCode c) {
  return static_cast<int>(c);
}

int parse_failure(CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() == 0) {  // --help, --version: print to stdout, succeed
    app.exit(e);
    return 0;
  }
  io::error(std::string(e.what()) + " (see --help)");
  return code(io::ExitCode::usage);
}
}  // namespace

void add_common_options(CLI::App& app, const std::string& footer) {
  app.add_flag("-q,--quiet", g_quiet, "Print no progress messages on stderr (warnings still show)");
  app.set_version_flag("--version", std::string("saferoute ") + kVersion);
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

CLI::Option* add_position_option(CLI::App& app, const std::string& name, std::vector<double>& value,
                                 const std::string& description) {
  return app.add_option(name, value, description)
      ->expected(3)
      ->delimiter(',')
      ->option_text("X,Y,Z");
}

int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  io::set_program_name(app.get_name());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_failure(app, e);
  }
  io::set_quiet(g_quiet);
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

}  // namespace saferoute::cli
