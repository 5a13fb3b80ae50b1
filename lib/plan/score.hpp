// Scoring planned paths under arousal models, on dense rules rather than the planner's
// nodes: what path-eval writes. Any model scores any path, so a path planned with one
// model (a learned one) can be judged by another (the simulator's truth).
#pragma once

#include <string>
#include <vector>

#include "model/model.hpp"
#include "plan/problem.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

struct ScoreSettings {
  double threshold = 0.0;  // b_a of the penalty (arousal units)
  double gamma = 0.0;      // its weight (1/arousal^2)
  double above = 0.0;      // the level for time_above_s (arousal units)
  double max_gap_s = 1.0;  // flights: a longer step between samples is a hole, not flown
};

struct HumanScore {
  double min_distance_m = 0.0;    // exact, from the head (3-D)
  double arousal_integral = 0.0;  // integral of f over [0, t_f] (arousal units x s)
  double arousal_peak = 0.0;      // max of f over [0, t_f]
  double time_above_s = 0.0;      // measure of {t : f(t) > above}
};

struct PathScore {
  double duration_s = 0.0;
  double penalty = 0.0;  // gamma * integral of sum_h max(0, f_h - b_a)^2 dt
  double cost = 0.0;     // duration_s + penalty: the paper's J
  std::vector<HumanScore> humans;
};

// The integrals by adaptive Gauss-Kronrod (kDensePenaltyRule, the rule path-plan checks
// its own penalty with, so the two agree on a path planned with the same model); the
// peak and the crossings of `above` from kVerificationSamples uniform samples, refined by
// golden section and bisection to 1e-12 of t_f.
PathScore score_path(const Problem& problem, const Trajectory& trajectory,
                     const model::ArousalModel& model, const ScoreSettings& settings);

// A flight as flown (a replanner's realised flight, or a path's samples): the robot's
// world position and velocity at increasing times from the flight's start.
struct FlightSample {
  double t_s = 0.0;
  Eigen::Vector3d position, velocity;  // m, m/s
};
// The same figures on the samples: the distance and the peak at them, the integrals and
// the time above by the trapezoidal rule (the level's crossings interpolated linearly).
// A step longer than settings.max_gap_s is a hole in the record (a dropped stream): it is
// not integrated over and not counted in duration_s, so that a flight with holes scores
// as its flown pieces together.
PathScore score_flight(const Problem& problem, const std::vector<FlightSample>& flight,
                       const model::ArousalModel& model, const ScoreSettings& settings);
// A flight CSV: t_s, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps (other columns ignored; path-
// plan's samples CSV is one), at least two rows, times increasing.
std::vector<FlightSample> read_flight(const std::string& path);
// The steps of `flight` longer than `max_gap_s`: how many, and the longest (s).
struct FlightGaps {
  std::size_t count = 0;
  double longest_s = 0.0;
};
FlightGaps flight_gaps(const std::vector<FlightSample>& flight, double max_gap_s);

struct NamedPath {
  std::string name;
  Trajectory trajectory;
  std::vector<FlightSample> flight;  // scored instead of the trajectory when not empty
};
struct NamedScoringModel {
  std::string name;
  const model::ArousalModel* model;
};
// One row per path x model: path, model, duration_s, threshold, gamma, penalty, cost,
// above, then per human h: min_distance_h<h>_m, arousal_integral_h<h>, arousal_peak_h<h>,
// time_above_h<h>_s. On `threads` threads (0: all cores); the same bytes for any count.
std::string scores_csv(const Problem& problem, const std::vector<NamedPath>& paths,
                       const std::vector<NamedScoringModel>& models, const ScoreSettings& settings,
                       int threads = 0);

}  // namespace saferoute::plan
