// Messages for people go to stderr, prefixed with the tool's name ("vr-simulate: ...").
// stdout carries data only.
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace saferoute::io {

// Set once by the tool runner; "saferoute" until then.
void set_program_name(std::string_view name);
const std::string& program_name();

// Quiet mode silences info(), and repeats of a warn() (each warning is printed once); never
// error().
void set_quiet(bool quiet);

// The library names no command-line flag: where a message tells the user which setting to
// change, it writes option("sc-unit"), an option reference that every message printed here shows
// as the running tool's spelling of it: the one set_option_spellings gave for the key
// (feature-extract's sampling rate is its phasic rate), else two dashes and the key.
std::string option(std::string_view key);
void set_option_spellings(std::map<std::string, std::string, std::less<>> spellings);
// `message` with every option reference replaced by its spelling.
std::string spelled(std::string_view message);

void info(std::string_view message);
void warn(std::string_view message);
void error(std::string_view message);

}  // namespace saferoute::io
