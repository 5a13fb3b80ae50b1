// The planner's front end: before any NLP, a search for the ways past the people and
// obstacles. It proves that a scene has no corridor before any solve, and its ways are
// the starts of a 2-D problem that none of the smooth curves solves (a straight line
// through a group, a bow into a tree).
//
// The search works in the horizontal plane. Every keep-out becomes a disc: a person's
// clearance (2-D: cut by the flight altitude's height difference), a circle or cylinder,
// and in 3-D a sphere or a person's clearance sphere whose height range meets the heights
// between start and goal (taken whole: the search does not fly over). A walking person's
// disc stands where they are when the straight flight passes them, grown by a second of
// their walk. The nodes are the start, the goal and the vertices of a polygon around each
// disc (grown by a margin, so that a smooth curve through them keeps clear); two nodes are
// joined when the segment between them misses every disc and stays in the region. The
// shortest way (Dijkstra, by length) is the first; the others are the shortest ways that
// pass one of the discs near it on the other side (the side it takes is closed by a ray
// from the disc's centre out to the region's edge): homotopy-distinct by construction.
//
// A scene where even the exact discs (no margin, a finer polygon) of the people and
// obstacles that cannot be flown round in another way (fixed; in 3-D, only cylinders and
// spheres spanning the region's height) leave no way is reported as having no corridor,
// with the keep-outs that close it.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "plan/problem.hpp"
#include "plan/trajectory.hpp"

namespace saferoute::plan {

struct CorridorOptions {
  int ways = 4;              // at most this many ways
  int polygon_vertices = 8;  // around each disc (its sides are tangent to the grown disc)
  // Each disc is grown to radius * inflation + margin_m: a curve fitted through the
  // polygon cuts its corners by a few percent of the way's length.
  double inflation = 1.15, margin_m = 0.5;
  // The discs whose side is changed to find the other ways: the nearest to the first way.
  int flipped_discs = 6;
};

// One way: a polyline from start to goal in the horizontal plane, and the side of each
// keep-out it passes (+1 left of the line from start to goal, -1 right, 0 for a keep-out
// beyond either end or left out of the search).
struct Way {
  std::vector<Eigen::Vector2d> waypoints;
  std::vector<int> sides;  // per keep_outs(problem) entry
  double length_m = 0.0;
};

struct CorridorSearch {
  std::vector<Way> ways;  // the shortest first
  bool blocked = false;   // no way exists among the exact discs that cannot be flown round
  std::string reason;     // why (names the keep-outs) when blocked
};

CorridorSearch find_corridors(const Problem& problem, const CorridorOptions& options = {});

// A Bernstein curve of the problem's degree along a way: the end control points from the
// boundary positions and velocities, the interior ones on the way (in 3-D the height from
// the start's to the goal's in proportion to the distance flown), the duration the least
// that meets the speed and acceleration limits on its derivative curves' control points
// (else the one that exceeds them least), times `time_factor`. A start for the solver: it
// cuts the polygons' corners.
Trajectory curve_along(const Problem& problem, const Way& way, double time_factor);

// The least duration, from `duration_s` up, at which `curve` (a curve for each duration:
// with boundary velocities its shape changes with it) keeps the speed and acceleration on
// its derivative curves' control points within the problem's limits (fixed-point steps).
double least_feasible_duration(const Problem& problem,
                               const std::function<Trajectory(double)>& curve, double duration_s);

}  // namespace saferoute::plan
