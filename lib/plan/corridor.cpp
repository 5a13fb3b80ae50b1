#include "plan/corridor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "plan/formulation.hpp"

namespace saferoute::plan {
namespace {

struct Disc {
  Eigen::Vector2d centre;
  double radius = 0.0;  // the exact keep-out in the plane
  double grown = 0.0;   // what the search keeps out
  std::size_t keep_out = 0;
  bool wall = false;  // cannot be flown round another way (over, under, or waited out)
};

// The chord's frame, for sides and walkers' times.
struct Chord {
  Eigen::Vector2d start, direction, normal;
  double length = 0.0;
  double along(const Eigen::Vector2d& p) const { return (p - start).dot(direction); }
};

Chord chord_of(const Problem& p) {
  Chord c;
  c.start = p.start.position.head(2);
  const Eigen::Vector2d d = p.goal.position.head(2) - c.start;
  c.length = d.norm();
  c.direction = c.length > 0.0 ? Eigen::Vector2d(d / c.length) : Eigen::Vector2d::UnitX();
  c.normal = {-c.direction.y(), c.direction.x()};
  return c;
}

// The keep-outs as discs in the plane (see the header), grown as the options say.
std::vector<Disc> discs_of(const Problem& p, const std::vector<KeepOut>& keep, const Chord& chord,
                           const CorridorOptions& o) {
  const double t_line = straight_line_time(p, chord.length);
  double low = -INFINITY, high = INFINITY;  // the heights flown between start and goal
  if (p.dimension == 3) {
    low = std::min(p.start.position(2), p.goal.position(2));
    high = std::max(p.start.position(2), p.goal.position(2));
  }
  std::vector<Disc> discs;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const KeepOut& ko = keep[k];
    Disc d;
    d.keep_out = k;
    // Where a walker is when the straight flight passes them.
    double t = 0.0;
    if (ko.moves()) {
      for (int i = 0; i < 2; ++i)
        t = t_line * std::clamp(chord.along(ko.center_at(t).head(2)) / std::max(chord.length, 1e-9),
                                0.0, 1.0);
    }
    const Eigen::VectorXd centre = ko.center_at(t);
    d.centre = centre.head(2);
    double r2 = ko.radius_m * ko.radius_m - ko.offset_m2;
    if (ko.axes.size() == 3) {  // a ball: its section at the nearest height flown
      const double z = centre(2), dz = z - std::clamp(z, low, high);
      r2 -= dz * dz;
      d.wall =
          !ko.moves() && z - ko.radius_m <= p.region.min(2) && z + ko.radius_m >= p.region.max(2);
    } else {
      d.wall = !ko.moves();
    }
    if (r2 <= 0.0) continue;  // flown over or under
    d.radius = std::sqrt(r2);
    double walk = 0.0;
    if (ko.moves()) walk = (ko.center_at(t + 0.5) - ko.center_at(t - 0.5)).head(2).norm();
    d.grown = d.radius * o.inflation + o.margin_m + walk;
    // The start and goal stay outside what the search keeps out.
    for (const Eigen::VectorXd* end : {&p.start.position, &p.goal.position}) {
      const double gap = ((*end).head(2) - d.centre).norm();
      if (gap < d.grown) d.grown = std::max(std::min(d.radius, gap), gap * 0.999);
    }
    discs.push_back(d);
  }
  return discs;
}

// The distance from c to the segment a-b.
double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                           const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((c - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - c).norm();
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// The visibility graph: nodes 0 (start) and 1 (goal), then the discs' polygons.
struct Graph {
  std::vector<Eigen::Vector2d> nodes;
  Eigen::MatrixXd length;  // infinity where two nodes do not see each other
};

bool inside_region(const Problem& p, const Eigen::Vector2d& x) {
  return x.x() >= p.region.min(0) && x.x() <= p.region.max(0) && x.y() >= p.region.min(1) &&
         x.y() <= p.region.max(1);
}

Graph visibility_graph(const Problem& p, const std::vector<Disc>& discs, int vertices) {
  Graph g;
  g.nodes = {p.start.position.head(2), p.goal.position.head(2)};
  const double stretch = 1.0 / std::cos(std::numbers::pi / vertices);  // sides tangent to the disc
  for (const Disc& d : discs) {
    for (int v = 0; v < vertices; ++v) {
      const double angle = 2.0 * std::numbers::pi * (v + 0.5) / vertices;
      const Eigen::Vector2d x =
          d.centre + d.grown * stretch * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      bool free = inside_region(p, x);
      for (const Disc& e : discs) free = free && (x - e.centre).norm() >= e.grown;
      if (free) g.nodes.push_back(x);
    }
  }
  const auto n = static_cast<Eigen::Index>(g.nodes.size());
  g.length = Eigen::MatrixXd::Constant(n, n, INFINITY);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const Eigen::Vector2d &a = g.nodes[static_cast<std::size_t>(i)],
                            &b = g.nodes[static_cast<std::size_t>(j)];
      bool clear = true;
      for (const Disc& d : discs) {
        // Tangent sides touch their own disc: a hair's shrink keeps them.
        if (distance_to_segment(a, b, d.centre) < d.grown * (1.0 - 1e-9)) {
          clear = false;
          break;
        }
      }
      if (clear) g.length(i, j) = g.length(j, i) = (b - a).norm();
    }
  }
  return g;
}

// A segment no way may cross (a disc's centre out past the region's edge), or none.
struct Barrier {
  Eigen::Vector2d from, to;
};

// The shortest polyline from start to goal (dense Dijkstra: the graphs have a few hundred
// nodes at most).
std::optional<std::vector<Eigen::Vector2d>> shortest_way(const Graph& g,
                                                         const std::optional<Barrier>& barrier) {
  const std::size_t n = g.nodes.size();
  std::vector<double> distance(n, INFINITY);
  std::vector<int> previous(n, -1);
  std::vector<bool> done(n, false);
  distance[0] = 0.0;
  for (;;) {
    int u = -1;
    for (std::size_t i = 0; i < n; ++i)
      if (!done[i] && std::isfinite(distance[i]) && (u < 0 || distance[i] < distance[u]))
        u = static_cast<int>(i);
    if (u < 0) return std::nullopt;
    if (u == 1) break;
    done[static_cast<std::size_t>(u)] = true;
    for (std::size_t v = 0; v < n; ++v) {
      const double l = g.length(u, static_cast<Eigen::Index>(v));
      if (done[v] || !std::isfinite(l) || distance[u] + l >= distance[v]) continue;
      if (barrier && segments_cross(g.nodes[static_cast<std::size_t>(u)], g.nodes[v], barrier->from,
                                    barrier->to))
        continue;
      distance[v] = distance[static_cast<std::size_t>(u)] + l;
      previous[v] = u;
    }
  }
  std::vector<Eigen::Vector2d> way;
  for (int v = 1; v >= 0; v = previous[static_cast<std::size_t>(v)])
    way.push_back(g.nodes[static_cast<std::size_t>(v)]);
  std::reverse(way.begin(), way.end());
  return way;
}

// The side of `centre` a polyline passes: where it first crosses the line through the
// centre across the chord. 0 for a centre beyond either end of the chord.
int side_of(const std::vector<Eigen::Vector2d>& way, const Chord& chord,
            const Eigen::Vector2d& centre) {
  const double at = chord.along(centre);
  if (at <= 0.0 || at >= chord.length) return 0;
  for (std::size_t i = 0; i + 1 < way.size(); ++i) {
    const double a = chord.along(way[i]) - at, b = chord.along(way[i + 1]) - at;
    if ((a <= 0.0) == (b <= 0.0)) continue;
    const Eigen::Vector2d q = way[i] + (a / (a - b)) * (way[i + 1] - way[i]);
    return chord.normal.dot(q - centre) >= 0.0 ? 1 : -1;
  }
  return 0;
}

double distance_to(const std::vector<Eigen::Vector2d>& way, const Eigen::Vector2d& c) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < way.size(); ++i)
    best = std::min(best, distance_to_segment(way[i], way[i + 1], c));
  return best;
}

Way make_way(std::vector<Eigen::Vector2d> points, const std::vector<Disc>& discs,
             std::size_t keep_outs, const Chord& chord) {
  Way w;
  w.waypoints = std::move(points);
  w.sides.assign(keep_outs, 0);
  for (const Disc& d : discs) w.sides[d.keep_out] = side_of(w.waypoints, chord, d.centre);
  for (std::size_t i = 0; i + 1 < w.waypoints.size(); ++i)
    w.length_m += (w.waypoints[i + 1] - w.waypoints[i]).norm();
  return w;
}

// The region's horizontal extent, to carry a barrier past its edge.
double region_span(const Problem& p) {
  return (p.region.max.head(2) - p.region.min.head(2)).norm();
}

// Why no way exists: the groups of overlapping walls whose removal opens one.
std::string blocked_reason(const Problem& p, const std::vector<KeepOut>& keep,
                           const std::vector<Disc>& walls, int vertices) {
  std::vector<int> group(walls.size(), -1);
  int groups = 0;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    if (group[i] >= 0) continue;
    std::vector<std::size_t> stack{i};
    group[i] = groups;
    while (!stack.empty()) {
      const std::size_t a = stack.back();
      stack.pop_back();
      for (std::size_t b = 0; b < walls.size(); ++b) {
        if (group[b] < 0 &&
            (walls[a].centre - walls[b].centre).norm() < walls[a].radius + walls[b].radius) {
          group[b] = groups;
          stack.push_back(b);
        }
      }
    }
    ++groups;
  }
  std::string names;
  for (int g = 0; g < groups; ++g) {
    std::vector<Disc> others;
    std::string members;
    for (std::size_t i = 0; i < walls.size(); ++i) {
      if (group[i] == g) {
        members += (members.empty() ? "" : ", ") + keep[walls[i].keep_out].name;
      } else {
        others.push_back(walls[i]);
      }
    }
    if (shortest_way(visibility_graph(p, others, vertices), std::nullopt))
      names += (names.empty() ? "" : "; ") + members;
  }
  return "no corridor from the start to the goal: every way within the region is closed by " +
         (names.empty() ? std::string("the keep-outs together") : names) +
         " (clearances and obstacles that overlap or meet the region's edge)";
}

// The largest speed and acceleration on the control points of the trajectory's derivative
// curves over their limits (0 without one): by the convex-hull property, bounds on the
// whole flight; 1 is at the limit.
struct LimitRatios {
  double speed = 0.0, acceleration = 0.0;
};
LimitRatios limit_ratios(const Problem& p, const Trajectory& t) {
  LimitRatios r;
  if (p.max_speed_mps)
    r.speed = std::sqrt(t.velocity_points().rowwise().squaredNorm().maxCoeff()) / *p.max_speed_mps;
  if (p.max_acceleration_mps2)
    r.acceleration = std::sqrt(t.acceleration_points().rowwise().squaredNorm().maxCoeff()) /
                     *p.max_acceleration_mps2;
  return r;
}
// The larger of the two ratios: at most 1 where the trajectory meets both limits.
double excess_over_limits(const Problem& p, const Trajectory& t) {
  const LimitRatios r = limit_ratios(p, t);
  return std::max(r.speed, r.acceleration);
}

}  // namespace

CorridorSearch find_corridors(const Problem& p, const CorridorOptions& o) {
  CorridorSearch out;
  const Chord chord = chord_of(p);
  const std::vector<KeepOut> keep = keep_outs(p);
  const std::size_t count = keep.size();
  const std::vector<Disc> discs = discs_of(p, keep, chord, o);
  const Graph graph = visibility_graph(p, discs, o.polygon_vertices);
  std::optional<std::vector<Eigen::Vector2d>> first = shortest_way(graph, std::nullopt);
  if (!first) {
    // The grown discs may close a gap that the exact ones leave: search among the exact
    // walls (fixed: nothing to grow by), finely; none there is the proof that no corridor
    // exists.
    constexpr int kFine = 32;
    CorridorOptions exact = o;
    exact.inflation = 1.0;
    exact.margin_m = 0.0;
    std::vector<Disc> walls;
    for (const Disc& d : discs_of(p, keep, chord, exact))
      if (d.wall) walls.push_back(d);
    first = shortest_way(visibility_graph(p, walls, kFine), std::nullopt);
    if (!first) {
      out.blocked = true;
      out.reason = blocked_reason(p, keep, walls, kFine);
      return out;
    }
    out.ways.push_back(make_way(*first, walls, count, chord));
    return out;
  }
  out.ways.push_back(make_way(*first, discs, count, chord));
  // The other ways: the nearest discs to the first way, each passed on its other side.
  std::vector<std::pair<double, std::size_t>> nearest;
  for (std::size_t i = 0; i < discs.size(); ++i)
    if (out.ways.front().sides[discs[i].keep_out] != 0)
      nearest.emplace_back(distance_to(*first, discs[i].centre) - discs[i].grown, i);
  std::sort(nearest.begin(), nearest.end());
  const double span = region_span(p);
  for (std::size_t k = 0; k < nearest.size() && k < static_cast<std::size_t>(o.flipped_discs) &&
                          out.ways.size() < static_cast<std::size_t>(o.ways);
       ++k) {
    const Disc& d = discs[nearest[k].second];
    const int side = out.ways.front().sides[d.keep_out];
    const Barrier barrier{d.centre, d.centre + side * span * chord.normal};
    const auto other = shortest_way(graph, barrier);
    if (!other) continue;
    Way w = make_way(*other, discs, count, chord);
    const bool known = std::any_of(out.ways.begin(), out.ways.end(),
                                   [&](const Way& v) { return v.sides == w.sides; });
    if (!known) out.ways.push_back(std::move(w));
  }
  return out;
}

double least_feasible_duration(const Problem& p, const std::function<Trajectory(double)>& curve,
                               double duration_s) {
  for (int step = 0; step < 50; ++step) {
    // A curve's speed scales with 1 / t_f, its acceleration with 1 / t_f^2.
    const LimitRatios r = limit_ratios(p, curve(duration_s));
    const double stretch = std::max({1.0, r.speed, std::sqrt(r.acceleration)});
    if (stretch <= 1.0 + 1e-9) break;
    duration_s *= stretch;
  }
  return duration_s;
}

Trajectory curve_along(const Problem& p, const Way& way, double time_factor) {
  const int n = p.degree, dim = p.dimension;
  std::vector<double> at{0.0};  // the distance along the way at each waypoint
  for (std::size_t i = 0; i + 1 < way.waypoints.size(); ++i)
    at.push_back(at.back() + (way.waypoints[i + 1] - way.waypoints[i]).norm());
  // The point of the way a fraction `a` of its length along (3-D: the height in proportion).
  auto point = [&](double a) {
    const double d = a * at.back();
    std::size_t i = 0;
    while (i + 2 < at.size() && at[i + 1] < d) ++i;
    const double span = at[i + 1] - at[i];
    const double u = span > 0.0 ? std::clamp((d - at[i]) / span, 0.0, 1.0) : 0.0;
    Eigen::VectorXd x(dim);
    x.head(2) = way.waypoints[i] + u * (way.waypoints[i + 1] - way.waypoints[i]);
    if (dim == 3) x(2) = p.start.position(2) + a * (p.goal.position(2) - p.start.position(2));
    return x;
  };
  // For a duration: the interior control points P_2 .. P_{N-2} on the way, each where the
  // cubic Hermite curve from start to goal with the boundary velocities (the smooth guess,
  // whose timing meets the boundary states) has covered the same fraction of its length
  // as at its Greville abscissa k / N. The curve then follows its control polygon (the
  // variation diminishing property): no least-squares fit, whose control points oscillate
  // about a polyline and would bound the speed far above the curve's.
  constexpr int kFine = 256;
  Eigen::VectorXd grid(kFine + 1);
  for (int i = 0; i <= kFine; ++i) grid(i) = static_cast<double>(i) / kFine;
  const Eigen::MatrixXd cubic_at_grid = bernstein::value_matrix(3, grid);
  auto curve = [&](double duration_s) {
    bernstein::Points hermite(4, dim);
    hermite.row(0) = p.start.position.transpose();
    hermite.row(1) = (p.start.position + p.start.velocity * duration_s / 3.0).transpose();
    hermite.row(2) = (p.goal.position - p.goal.velocity * duration_s / 3.0).transpose();
    hermite.row(3) = p.goal.position.transpose();
    const Eigen::MatrixXd h = cubic_at_grid * hermite;
    Eigen::VectorXd covered = Eigen::VectorXd::Zero(kFine + 1);
    for (int i = 1; i <= kFine; ++i) covered(i) = covered(i - 1) + (h.row(i) - h.row(i - 1)).norm();
    if (covered(kFine) > 0.0) covered /= covered(kFine);
    bernstein::Points q(n + 1, dim);
    q.row(0) = p.start.position.transpose();
    q.row(1) = (p.start.position + p.start.velocity * duration_s / n).transpose();
    q.row(n - 1) = (p.goal.position - p.goal.velocity * duration_s / n).transpose();
    q.row(n) = p.goal.position.transpose();
    for (int k = 2; k <= n - 2; ++k) {
      const double x = static_cast<double>(k) * kFine / n;
      const auto i = std::min(static_cast<int>(x), kFine - 1);
      q.row(k) = point(covered(i) + (x - i) * (covered(i + 1) - covered(i))).transpose();
    }
    return Trajectory{q, duration_s};
  };
  // The shortest duration at which the curve meets the limits on its control points: not a
  // fixed-point iteration as for the smooth guesses (with cruising ends a longer flight
  // must slow down, which can need more acceleration), but the first of growing durations
  // that does, then bisection; if none does, the one that exceeds them least.
  const double shortest = straight_line_time(p, at.back());
  double best = shortest, best_excess = INFINITY, below = 0.0;
  for (double t = 0.8 * shortest; t < 8.0 * shortest; t *= 1.15) {
    const double e = excess_over_limits(p, curve(t));
    if (e <= 1.0) {
      double low = below > 0.0 ? below : 0.5 * t, high = t;
      for (int step = 0; step < 6; ++step) {
        const double mid = 0.5 * (low + high);
        (excess_over_limits(p, curve(mid)) <= 1.0 ? high : low) = mid;
      }
      return curve(time_factor * high);
    }
    if (e < best_excess) {
      best_excess = e;
      best = t;
    }
    below = t;
  }
  return curve(best);
}

}  // namespace saferoute::plan
