// One run wrapper for every saferoute tool: parse the command line, run the body, map
// every failure to a sysexits code and a "tool: file:line:col: what" message on stderr,
// and check that stdout was written completely.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace saferoute::cli {

// Runs `body` after `app` parsed argv. Returns the process exit code:
// 0 ok (also for --help), 64 usage, 65 bad data, 66 missing input, 74 I/O, 70 internal.
int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

// Adds the options every tool has (--quiet, --version) and the help footer on exit codes.
// `footer` comes first in the footer: formats of inputs and outputs, examples.
void add_common_options(CLI::App& app, const std::string& footer = "");

// A validator whose description stays out of the option's type name in --help (the
// option's own description states the range, in words, with the unit).
CLI::Validator quiet(CLI::Validator validator);

// A position "X,Y,Z" in metres as an option.
CLI::Option* add_position_option(CLI::App& app, const std::string& name, std::vector<double>& value,
                                 const std::string& description);

}  // namespace saferoute::cli
