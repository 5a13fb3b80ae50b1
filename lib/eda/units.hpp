// The unit of a skin-conductance channel as files state it (an EDF physical dimension, a BIDS
// sidecar's Units, an XDF channel's unit) or as a user names it: conductance, or the
// resistance that some amplifiers export (converted sample by sample, as PsPM does).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace saferoute::eda {

struct ConductanceUnit {
  enum class Kind { conductance, resistance };
  Kind kind = Kind::conductance;
  // Conductance: microsiemens per unit; resistance: ohms per unit.
  double scale = 1.0;
  std::string name = "uS";  // the canonical spelling: uS, nS, mS, S, Ohm, kOhm, MOhm

  // A value in this unit as conductance in uS (a resistance must be positive: NaN if not).
  double to_uS(double value) const;
  bool operator==(const ConductanceUnit& other) const { return name == other.name; }
};

// The unit a text names, in the spellings files use (uS, µS, μS, microsiemens, micromho,
// nS, mS, S, siemens; Ohm, Ω, kOhm, kΩ, kiloohm, MOhm, MΩ, megaohm; any case where that is
// not ambiguous: "ms" is millisiemens only as "mS"), or nothing.
std::optional<ConductanceUnit> parse_conductance_unit(std::string_view text);

// A unit field that states nothing: empty, blank, "-", "n/a", "none", "unknown" (any case).
bool states_no_unit(std::string_view text);

}  // namespace saferoute::eda
