// Messages for people go to stderr, prefixed with the tool's name ("vr-simulate: ...").
// stdout carries data only.
#pragma once

#include <string>
#include <string_view>

namespace saferoute::io {

// Set once by the tool runner; "saferoute" until then.
void set_program_name(std::string_view name);
const std::string& program_name();

// Quiet mode silences info(), and repeats of a warn() (each warning is printed once); never
// error().
void set_quiet(bool quiet);

void info(std::string_view message);
void warn(std::string_view message);
void error(std::string_view message);

}  // namespace saferoute::io
