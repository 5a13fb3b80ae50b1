// Does a model rank flight paths as the truth does? A planner trades time for comfort by
// comparing paths, so a model is good for planning when it orders paths like the truth:
// this module draws a family of candidate paths for a problem that spans what a planner
// decides (which side of each person, how close, how fast through the near zone, how
// long), scores each under every model, and compares each model's order with the truth's
// by Kendall's tau-b and Spearman's rho.
//
// Two measures per path and model, both what a planner's cost sees:
//   peak:   the largest predicted arousal over the flight and the people;
//   excess: the sum over the people of the integral of max(0, f_h(t) - L_h)^2, with L_h
//           the model's own far-field level for person h (its prediction with the robot at
//           the problem's start state): the paper's penalty with b_a at that level.
// The raw integral of f is not a ranking measure: it counts each model's baseline times
// the flight's duration, so it ranks longer flights as more arousing whatever their
// distance.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/evaluate.hpp"
#include "model/model.hpp"
#include "plan/problem.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

struct FamilyOptions {
  std::size_t paths = 48;      // candidates drawn (the straight line is the first of them)
  std::uint64_t seed = 1;      // of the draws
  double max_offset_m = 15.0;  // the farthest a candidate passes a person (m)
  double slowest = 1.6;        // durations from 1 to this times the time at the top speed
  int degree = 24;             // of each candidate's Bernstein polynomial
};

// One candidate and what was drawn for it: per person the side it passes on (+1 left of
// the line from start to goal, -1 right) and the lateral distance from the head it was
// bent to there (m), in 3-D also a height offset (m); its duration relative to the time
// at the top speed, and how much slower than its mean speed it flies at mid-flight.
struct Candidate {
  std::string name;  // "c01", "c02", ...
  Trajectory trajectory;
  std::vector<int> side;
  std::vector<double> offset_m, height_offset_m;
  double duration_factor = 1.0, slowdown = 0.0;
};

// `options.paths` candidates from start to goal, deterministic for the seed: the first the
// straight line at the top speed, the others bent past each person on a drawn side to a
// drawn distance (from the person's clearance to max_offset_m), at a drawn duration and
// mid-flight slowdown. They keep the start and goal positions; they need not keep the
// problem's limits or obstacles (a model is judged on the order it gives, not on
// whether a planner could fly them).
std::vector<Candidate> candidate_family(const Problem& problem, const FamilyOptions& options);

// A model's far-field level per person: its prediction with the robot at the start
// position at the start velocity, at t = 0.
std::vector<double> far_field_levels(const Problem& problem, const model::ArousalModel& model);

struct PathArousal {
  double peak = 0.0;            // max over people and time of f
  double excess = 0.0;          // sum over people of the integral of max(0, f - L_h)^2 (units^2 s)
  double min_distance_m = 0.0;  // the closest the path comes to any head (3-D)
};
// On `samples` uniform times (the integral by the trapezoidal rule).
PathArousal path_arousal(const Problem& problem, const Trajectory& trajectory,
                         const model::ArousalModel& model, const std::vector<double>& far_levels,
                         int samples = 2001);

// Rank correlations of two equally long series (ties share their mean rank, tau-b corrects
// for them); NaN for fewer than two values or a constant series.
double spearman_rho(const std::vector<double>& a, const std::vector<double>& b);
double kendall_tau(const std::vector<double>& a, const std::vector<double>& b);

struct RankAgreement {
  std::string model;
  double tau_peak = 0.0, rho_peak = 0.0, tau_excess = 0.0, rho_excess = 0.0;
};
struct RankingReport {
  std::vector<Candidate> family;
  std::vector<std::string> models;                // the truth first
  std::vector<std::vector<PathArousal>> arousal;  // [model][candidate]
  std::vector<RankAgreement> agreement;           // each model but the truth against it
};
// Scores the family under `truth` and each model and ranks them against the truth (0 for
// a model, or a truth, that gives every path the same value: it orders none of them); on
// `threads` threads (0: all cores), the same figures for any count.
RankingReport rank_models(const Problem& problem, const std::vector<Candidate>& family,
                          const model::NamedModel& truth,
                          const std::vector<model::NamedModel>& models, int threads = 0);

// The agreement table (model, paths, kendall_tau_peak, spearman_peak, kendall_tau_excess,
// spearman_excess) and the per-path table (path, its draws, then per model min_distance,
// peak and excess).
std::string agreement_csv(const RankingReport& report);
std::string family_csv(const RankingReport& report);

}  // namespace saferoute::plan
