// The physical ranges every reader checks its numbers against, in one table. A value
// outside its range is bad data (io::ExitCode::data, with the file, line and column); NaN and
// infinities are never in range. The bounds are far outside any real study, so they only
// catch wrong units and corrupt values, and they keep every computation finite: squares of
// positions, products of rates and durations.
#pragma once

#include <string>

#include "io/error.hpp"

namespace saferoute::io {

struct Range {
  const char* quantity;  // "position"
  const char* unit;      // "m"
  double lowest;         // inclusive
  double highest;        // inclusive

  bool contains(double value) const { return value >= lowest && value <= highest; }
  // "position range -100000 to 100000 m"
  std::string describe() const;
};

namespace range {
// Time stamps: seconds from any origin, Unix time included (1e10 s is the year 2286).
inline constexpr Range time{"time", "s", -1e10, 1e10};
// Positions and lengths in a scene: 100 km from the origin.
inline constexpr Range position{"position", "m", -1e5, 1e5};
inline constexpr Range length{"length", "m", 0.0, 1e5};
// The distance between two positions in range.
inline constexpr Range distance{"distance", "m", 0.0, 4e5};
// Velocity components and distance rates: 1 km/s, several times any drone's top speed.
inline constexpr Range velocity{"velocity", "m/s", -1e3, 1e3};
// Angles in degrees; a tracker's unwrapped yaw may count many turns.
inline constexpr Range angle{"angle", "deg", -1e5, 1e5};
// A fraction, with room for rounding.
inline constexpr Range fraction{"fraction", "1", -1e-9, 1.0 + 1e-9};
// The cosine of an angle, with room for the rounding of a quotient.
inline constexpr Range cosine{"cosine", "1", -1.0 - 1e-9, 1.0 + 1e-9};
inline constexpr Range distance_rate{"distance rate", "m/s", -2e3, 2e3};
// A planner's limits: below 1 mm/s (1 mm/s^2) a flight of 100 km takes longer than a year.
inline constexpr Range speed_limit{"speed limit", "m/s", 1e-3, 1e3};
inline constexpr Range acceleration_limit{"acceleration limit", "m/s^2", 1e-3, 1e4};
// How far a bounded control point at a speed or acceleration limit may exceed the curve
// (a fraction of the limit): below 1e-4 the pieces it asks for are many more than a
// flight's 32 allow.
inline constexpr Range hull_tolerance{"hull tolerance", "fraction of the limit", 1e-4, 0.5};
// Skin conductance: human skin is 0.05 to 60 uS; values below kSkinConductanceOff_uS
// mean an electrode is off (a warning), values above 100 are nS or ADC counts.
inline constexpr Range skin_conductance{"skin conductance", "uS", 0.0, 100.0};
inline constexpr double kSkinConductanceOff_uS = 0.05;
// A phasic signal or driver (uS or uS/s), and the model's target y (normalised arousal).
inline constexpr Range phasic{"phasic signal", "uS or uS/s", -1e3, 1e3};
inline constexpr Range target{"target y", "arousal units", -1e6, 1e6};
// The planner's penalty weight gamma: beyond 1e12 the cost is the penalty alone.
inline constexpr Range penalty_weight{"penalty weight", "1/arousal^2", 0.0, 1e12};
// Sampling rates of any signal, and of skin conductance (an SCR rises in about 1 s).
inline constexpr Range rate{"sampling rate", "Hz", 0.01, 1e5};
inline constexpr Range eda_rate{"skin-conductance sampling rate", "Hz", 1.0, 1e5};
// Durations (of a flight, a window, a gap): a year.
inline constexpr Range duration{"duration", "s", 0.0, 3.2e7};
// The most samples one series may imply (rate times duration): 1e8 doubles are 800 MB.
inline constexpr double kMaxSamples = 1e8;
}  // namespace range

// `value` if it is in `range`; else Error(data) at `where`:
// "'x_m' = 1e+308 is outside the position range -100000 to 100000 m".
double check_range(const Range& range, double value, const std::string& name,
                   const Location& where = {});
// Error(data) if `samples` (a rate times a duration) is above range::kMaxSamples.
void check_sample_count(double samples, const std::string& what, const Location& where = {});

}  // namespace saferoute::io
