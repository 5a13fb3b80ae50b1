#include "plan/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "bernstein/bernstein.hpp"
#include "io/csv.hpp"
#include "model/parallel.hpp"
#include "plan/arousal.hpp"
#include "random/random.hpp"

namespace saferoute::plan {
namespace {

constexpr int kTargetSamples = 240;      // of each candidate's curve, for its fit
constexpr double kBumpWidth = 0.2;       // of a bend past a person, a fraction of the flight
constexpr double kEndTaper = 0.04;       // bends fade out this close to the ends
constexpr double kMaxSlowdown = 0.6;     // mid-flight speed down to 40% of the mean
constexpr double kDefaultSpeed_mps = 5;  // the reference speed of a problem without one

// The reference speed the durations are drawn against: the top speed, else the start's,
// else 5 m/s.
double reference_speed(const Problem& p) {
  if (p.max_speed_mps) return *p.max_speed_mps;
  const double start = p.start.velocity.norm();
  return start > 0.0 ? start : kDefaultSpeed_mps;
}

// A unit vector of the planning space across the line from start to goal (horizontal).
Eigen::VectorXd across(const Problem& p, const Eigen::VectorXd& along) {
  Eigen::VectorXd n = Eigen::VectorXd::Zero(p.dimension);
  const double horizontal = std::hypot(along(0), along(1));
  if (horizontal > 0.0) {
    n(0) = -along(1) / horizontal;
    n(1) = along(0) / horizontal;
  } else {
    n(0) = 1.0;  // a vertical flight: bend along x
  }
  return n;
}

// A bend's weight at u for a person passed at u_h: 1 there, fading to 0 at both ends.
double bend(double u, double u_h) {
  const double taper = (1.0 - std::exp(-std::pow(u / kEndTaper, 2))) *
                       (1.0 - std::exp(-std::pow((1.0 - u) / kEndTaper, 2)));
  return taper * std::exp(-std::pow((u - u_h) / kBumpWidth, 2));
}

// The Bernstein control points of `degree` closest in least squares to the curve's
// samples at uniform s, with the end points kept.
bernstein::Points fit_curve(const std::vector<Eigen::VectorXd>& samples, int degree) {
  const auto k = static_cast<Eigen::Index>(samples.size());
  const Eigen::Index dim = samples.front().size();
  const Eigen::MatrixXd basis =
      bernstein::value_matrix(degree, Eigen::VectorXd::LinSpaced(k, 0.0, 1.0));
  Eigen::MatrixXd target(k, dim);
  for (Eigen::Index i = 0; i < k; ++i) target.row(i) = samples[static_cast<std::size_t>(i)];
  bernstein::Points points(degree + 1, dim);
  points.row(0) = target.row(0);
  points.row(degree) = target.row(k - 1);
  const Eigen::MatrixXd rest =
      target - basis.col(0) * points.row(0) - basis.col(degree) * points.row(degree);
  points.middleRows(1, degree - 1) =
      basis.middleCols(1, degree - 1).colPivHouseholderQr().solve(rest);
  return points;
}

Candidate draw_candidate(const Problem& p, const FamilyOptions& o, Rng& rng, bool straight) {
  const Eigen::VectorXd a = p.start.position, b = p.goal.position;
  const double length = (b - a).norm();
  const Eigen::VectorXd along = (b - a) / length, normal = across(p, along);
  Candidate c;
  std::vector<double> u_h, lateral;  // where each person is passed, and the bend there
  for (const Human& h : p.humans) {
    const Eigen::Vector3d world = h.head_at(0.0);
    Eigen::VectorXd head(p.dimension);  // in the planning space (2-D: its ground position)
    for (int i = 0; i < p.dimension; ++i) head(i) = world(i);
    u_h.push_back(std::clamp((head - a).dot(along) / length, 0.1, 0.9));
    const int side = straight ? 0 : (rng.uniform() < 0.5 ? -1 : 1);
    const double offset =
        straight ? 0.0 : rng.uniform(std::max(h.clearance_m, 1.0), o.max_offset_m);
    const double height = straight || p.dimension < 3 ? 0.0 : rng.uniform(-0.5, 2.0);
    c.side.push_back(side);
    c.offset_m.push_back(offset);
    c.height_offset_m.push_back(height);
    lateral.push_back(side == 0 ? 0.0 : (head - a).dot(normal) + side * offset);
  }
  c.duration_factor = straight ? 1.0 : rng.uniform(1.0, o.slowest);
  c.slowdown = straight ? 0.0 : rng.uniform(0.0, kMaxSlowdown);
  std::vector<Eigen::VectorXd> samples;
  double arc = 0.0;
  for (int k = 0; k < kTargetSamples; ++k) {
    const double s = k / static_cast<double>(kTargetSamples - 1);
    // Slower at mid-flight: du/ds = 1 - slowdown cos(2 pi (s - 1/2)) >= 1 - slowdown.
    const double u =
        s - c.slowdown * std::sin(2.0 * std::numbers::pi * s) / (2.0 * std::numbers::pi);
    Eigen::VectorXd x = a + u * (b - a);
    for (std::size_t h = 0; h < u_h.size(); ++h) {
      x += lateral[h] * bend(u, u_h[h]) * normal;
      if (p.dimension == 3) x(2) += c.height_offset_m[h] * bend(u, u_h[h]);
    }
    if (p.dimension == 3) x(2) = std::max(x(2), 0.3);  // never into the ground
    if (!samples.empty()) arc += (x - samples.back()).norm();
    samples.push_back(std::move(x));
  }
  // At the reference speed the flight takes arc / v; its fastest moment is (1 + slowdown)
  // times its mean, so the drawn factor stretches the time from there.
  c.trajectory.duration_s = c.duration_factor * (1.0 + c.slowdown) * arc / reference_speed(p);
  c.trajectory.control_points = fit_curve(samples, o.degree);
  return c;
}

PathArousal arousal_on(const Problem& problem, const Trajectory& trajectory,
                       const ArousalField& field, const std::vector<double>& far_levels,
                       int samples) {
  PathArousal out;
  out.peak = -std::numeric_limits<double>::infinity();
  out.min_distance_m = std::numeric_limits<double>::infinity();
  const StateEvaluator states(trajectory);
  const double dt = trajectory.duration_s / (samples - 1);
  for (int k = 0; k < samples; ++k) {
    const State x = states.at(k / static_cast<double>(samples - 1));
    const Eigen::Vector3d position = to_world(problem, x.position, false),
                          velocity = to_world(problem, x.velocity, true);
    const double weight = (k == 0 || k == samples - 1) ? 0.5 * dt : dt;
    for (std::size_t h = 0; h < problem.humans.size(); ++h) {
      const Human& human = problem.humans[h];
      const double f = arousal_seen_by(field, human, x.t_s, position, velocity);
      const double above = std::max(0.0, f - far_levels[h]);
      out.peak = std::max(out.peak, f);
      out.excess += weight * above * above;
      out.min_distance_m = std::min(out.min_distance_m, (position - human.head_at(x.t_s)).norm());
    }
  }
  return out;
}

std::vector<double> far_levels_of(const Problem& problem, const ArousalField& field) {
  std::vector<double> levels;
  const Eigen::Vector3d position = to_world(problem, problem.start.position, false),
                        velocity = to_world(problem, problem.start.velocity, true);
  for (const Human& h : problem.humans)
    levels.push_back(arousal_seen_by(field, h, 0.0, position, velocity));
  return levels;
}

// Ranks from 1, ties at their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return v[i] < v[j]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = mean;
    i = j + 1;
  }
  return r;
}

}  // namespace

std::vector<Candidate> candidate_family(const Problem& problem, const FamilyOptions& options) {
  Rng rng(options.seed);
  std::vector<Candidate> family;
  for (std::size_t i = 0; i < options.paths; ++i) {
    family.push_back(draw_candidate(problem, options, rng, i == 0));
    char name[32];
    std::snprintf(name, sizeof name, "c%02zu", i + 1);
    family.back().name = name;
  }
  return family;
}

std::vector<double> far_field_levels(const Problem& problem, const model::ArousalModel& model) {
  return far_levels_of(problem, ArousalField(model));
}

PathArousal path_arousal(const Problem& problem, const Trajectory& trajectory,
                         const model::ArousalModel& model, const std::vector<double>& far_levels,
                         int samples) {
  return arousal_on(problem, trajectory, ArousalField(model), far_levels, samples);
}

double spearman_rho(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size();
  if (n < 2 || b.size() != n) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double mean = 0.5 * static_cast<double>(n + 1);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb)
                                : std::numeric_limits<double>::quiet_NaN();
}

double kendall_tau(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size();
  if (n < 2 || b.size() != n) return std::numeric_limits<double>::quiet_NaN();
  double concordant = 0.0, ties_a = 0.0, ties_b = 0.0, pairs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double da = a[i] - a[j], db = b[i] - b[j];
      pairs += 1.0;
      if (da == 0.0) ties_a += 1.0;
      if (db == 0.0) ties_b += 1.0;
      if (da != 0.0 && db != 0.0) concordant += (da > 0.0) == (db > 0.0) ? 1.0 : -1.0;
    }
  }
  const double denominator = std::sqrt((pairs - ties_a) * (pairs - ties_b));
  return denominator > 0.0 ? concordant / denominator : std::numeric_limits<double>::quiet_NaN();
}

RankingReport rank_models(const Problem& problem, const std::vector<Candidate>& family,
                          const model::NamedModel& truth,
                          const std::vector<model::NamedModel>& models, int threads) {
  RankingReport report;
  report.family = family;
  std::vector<const model::NamedModel*> all{&truth};
  for (const model::NamedModel& m : models) all.push_back(&m);
  report.arousal.assign(all.size(), std::vector<PathArousal>(family.size()));
  for (std::size_t m = 0; m < all.size(); ++m) {
    report.models.push_back(all[m]->name);
    const ArousalField field(all[m]->model);
    const std::vector<double> levels = far_levels_of(problem, field);
    model::run_lanes(family.size(), threads, [&](std::size_t c) {
      report.arousal[m][c] = arousal_on(problem, family[c].trajectory, field, levels, 2001);
    });
  }
  const auto series = [&](std::size_t m, double PathArousal::*measure) {
    std::vector<double> v;
    for (const PathArousal& a : report.arousal[m]) v.push_back(a.*measure);
    return v;
  };
  // A model that gives every path the same value orders none of them: 0.
  const auto defined = [](double c) { return std::isnan(c) ? 0.0 : c; };
  const auto true_peak = series(0, &PathArousal::peak),
             true_excess = series(0, &PathArousal::excess);
  for (std::size_t m = 1; m < all.size(); ++m) {
    const auto peak = series(m, &PathArousal::peak), excess = series(m, &PathArousal::excess);
    report.agreement.push_back({all[m]->name, defined(kendall_tau(peak, true_peak)),
                                defined(spearman_rho(peak, true_peak)),
                                defined(kendall_tau(excess, true_excess)),
                                defined(spearman_rho(excess, true_excess))});
  }
  return report;
}

std::string agreement_csv(const RankingReport& report) {
  io::CsvWriter w({{"model", 0},
                   {"truth", 0},
                   {"paths", 0},
                   {"kendall_tau_peak", 4},
                   {"spearman_peak", 4},
                   {"kendall_tau_excess", 4},
                   {"spearman_excess", 4}});
  for (const RankAgreement& a : report.agreement) {
    w.add(a.model).add(report.models.front()).add(static_cast<double>(report.family.size()));
    w.add(a.tau_peak).add(a.rho_peak).add(a.tau_excess).add(a.rho_excess);
    w.end_row();
  }
  return std::move(w).text();
}

std::string family_csv(const RankingReport& report) {
  std::vector<io::CsvColumn> columns{
      {"path", 0}, {"duration_s", 4}, {"duration_factor", 4}, {"slowdown", 4}};
  const std::size_t people = report.family.empty() ? 0 : report.family.front().side.size();
  for (std::size_t h = 1; h <= people; ++h) {
    columns.push_back({"side_h" + std::to_string(h), 0});
    columns.push_back({"offset_h" + std::to_string(h) + "_m", 3});
    columns.push_back({"height_offset_h" + std::to_string(h) + "_m", 3});
  }
  columns.push_back({"min_distance_m", 4});
  for (const std::string& m : report.models) {
    columns.push_back({"peak_" + m, 6});
    columns.push_back({"excess_" + m, 6});
  }
  io::CsvWriter w(columns);
  for (std::size_t c = 0; c < report.family.size(); ++c) {
    const Candidate& k = report.family[c];
    w.add(k.name).add(k.trajectory.duration_s).add(k.duration_factor).add(k.slowdown);
    for (std::size_t h = 0; h < people; ++h)
      w.add(static_cast<double>(k.side[h])).add(k.offset_m[h]).add(k.height_offset_m[h]);
    w.add(report.arousal.front()[c].min_distance_m);
    for (const auto& per_model : report.arousal) w.add(per_model[c].peak).add(per_model[c].excess);
    w.end_row();
  }
  return std::move(w).text();
}

}  // namespace saferoute::plan
