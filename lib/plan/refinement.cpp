#include "plan/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "plan/nnls.hpp"
#include "plan/verify.hpp"

namespace saferoute::plan {
namespace {

// The largest local maxima of f_beta along the path (per human), located by golden-section
// search between the samples around each sampled maximum above `floor`.
struct Peak {
  double s, value;
};
std::vector<Peak> arousal_peaks(const Formulation& f, const Trajectory& t, double floor) {
  const Problem& p = f.problem();
  std::vector<Peak> peaks;
  const int count = kVerificationSamples;
  const StateEvaluator states(t);
  for (const Human& h : p.humans) {
    const auto at = [&](double s) { return f.predicted_arousal(h, states, s); };
    std::vector<double> values(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i)
      values[static_cast<std::size_t>(i)] = at(static_cast<double>(i) / (count - 1));
    for (int i = 0; i < count; ++i) {
      const double v = values[static_cast<std::size_t>(i)];
      const bool left = i == 0 || v >= values[static_cast<std::size_t>(i) - 1];
      const bool right = i == count - 1 || v >= values[static_cast<std::size_t>(i) + 1];
      if (!left || !right || v <= floor) continue;
      double a = std::max(0.0, (i - 1.0) / (count - 1)), b = std::min(1.0, (i + 1.0) / (count - 1));
      const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
      double c = b - ratio * (b - a), d = a + ratio * (b - a), fc = at(c), fd = at(d);
      for (int k = 0; k < 40; ++k) {
        if (fc > fd) {
          b = d, d = c, fd = fc, c = b - ratio * (b - a), fc = at(c);
        } else {
          a = c, c = d, fc = fd, d = a + ratio * (b - a), fd = at(d);
        }
      }
      const Peak candidates[3] = {{static_cast<double>(i) / (count - 1), v}, {c, fc}, {d, fd}};
      peaks.push_back(
          *std::max_element(candidates, candidates + 3,
                            [](const Peak& x, const Peak& y) { return x.value < y.value; }));
    }
  }
  return peaks;
}

// A coarser scan than the verification's 4001 samples: the kinks only place panel ends, and
// a bump narrower than 0.1% of the flight that the scan misses still shows in the dense
// rule's disagreement, which halves every panel instead (the scan was 6% of a solve at 4001).
constexpr int kKinkScanSamples = 1001;

// Where the penalty's integrand switches on or off: the roots of max_h f_h(s) - b_a,
// bracketed on kKinkScanSamples uniform samples and bisected to 1e-12. LGL on panels that end at
// these kinks integrates a smooth function on each, instead of one with a kink inside.
std::vector<double> penalty_kinks(const Formulation& f, const Trajectory& t) {
  const Problem& p = f.problem();
  const StateEvaluator states(t);
  const auto excess = [&](double s) {
    const State state = states.at(s);
    double most = -INFINITY;
    for (const Human& h : p.humans) {
      most = std::max(most, f.predicted_arousal(h, state) - p.threshold);
    }
    return most;
  };
  std::vector<double> kinks;
  const int count = kKinkScanSamples;
  double previous = excess(0.0);
  for (int i = 1; i < count; ++i) {
    double a = static_cast<double>(i - 1) / (count - 1), b = static_cast<double>(i) / (count - 1);
    const double current = excess(b);
    if ((previous > 0.0) != (current > 0.0)) {
      const bool rising = current > 0.0;
      while (b - a > 1e-12) {
        const double middle = (a + b) / 2.0;
        ((excess(middle) > 0.0) == rising ? b : a) = middle;
      }
      kinks.push_back((a + b) / 2.0);
    }
    previous = current;
  }
  return kinks;
}

// The fewest nodes of a panel made by a split at a kink: LGL with 10 nodes integrates
// polynomials of degree 17 exactly, and between two kinks the integrand is smooth.
constexpr int kMinPanelNodes = 10;

// Panels that end at the kinks (the earlier ends stay, so a bump that moves back is still
// resolved). Each part of a split panel keeps the panel's density of nodes, at least
// kMinPanelNodes: the integrand is smooth between kinks, and the parts where it is zero
// need no more nodes than before (a rule with the whole panel's count on each part made
// the re-solve's arousal rows three times as many on the sample problem). With no new
// kink, every panel is halved and each half keeps the panel's count.
Rule split_at_kinks(const Rule& rule, const std::vector<double>& kinks,
                    const std::function<bool(double)>& active) {
  const std::vector<double>& breaks = rule.breaks;
  std::vector<double> added;
  for (double kink : kinks) {
    const bool known = std::any_of(breaks.begin(), breaks.end(),
                                   [&](double b) { return std::abs(b - kink) < 1e-9; });
    if (!known) added.push_back(kink);
  }
  const bool halve = added.empty();
  std::vector<double> next{0.0};
  std::vector<int> counts;
  for (int p = 0; p < rule.panels(); ++p) {
    const double a = breaks[static_cast<std::size_t>(p)],
                 b = breaks[static_cast<std::size_t>(p) + 1];
    const int n = rule.panel_nodes[static_cast<std::size_t>(p)];
    std::vector<double> inside;
    for (double k : added)
      if (k > a && k < b) inside.push_back(k);
    if (halve) inside.push_back((a + b) / 2.0);
    std::sort(inside.begin(), inside.end());
    inside.push_back(b);
    double from = a;
    for (double to : inside) {
      const int share = static_cast<int>(std::ceil(n * (to - from) / (b - a)));
      const bool keeps = halve || active((from + to) / 2.0);
      counts.push_back(keeps ? n : std::min(n, std::max(kMinPanelNodes, share)));
      next.push_back(to);
      from = to;
    }
  }
  return composite_lgl(next, counts);
}

bool penalty_checked(const Formulation& f) {
  const Problem& p = f.problem();
  return f.arousal() && !p.humans.empty() && (p.gamma > 0.0 || p.max_arousal);
}

// A piece is split when its hull gap is above the agreement and it is wider than the
// narrowest allowed.
bool loose(double gap, double width, const SolveOptions& o) {
  return gap > o.hull_tolerance && width > 1.5 / o.tuning.max_derivative_pieces;
}

// Control points this close to the limit (a fraction of it) may reach it at the next
// solve, which spends the slack that splitting gives: their gaps predict the next ones.
constexpr double kPredictedActive = 0.1;

// The breaks after halving every loose piece, and halving again while the current curve's
// pieces would still be loose once at the limit (so that one re-solve mostly suffices); the
// same breaks when no piece is loose.
std::vector<double> split_loose(const Trajectory& t, int order, const std::vector<double>& breaks,
                                const std::optional<double>& limit, const SolveOptions& o) {
  if (!limit) return breaks;
  std::vector<double> gaps = hull_gaps(t, order, breaks, *limit), current = breaks;
  for (;;) {
    std::vector<double> next{current.front()};
    for (std::size_t i = 0; i < gaps.size(); ++i) {
      if (loose(gaps[i], current[i + 1] - current[i], o))
        next.push_back((current[i] + current[i + 1]) / 2.0);
      next.push_back(current[i + 1]);
    }
    if (next.size() == current.size()) return current;
    current = std::move(next);
    gaps = hull_gaps(t, order, current, *limit, kPredictedActive);
  }
}

// The largest hull gap of one limit and whether a piece is loose (0 and no without it).
struct HullState {
  double largest = 0.0;
  bool refinable = false;
};
HullState hull_state(const Trajectory& t, int order, const std::vector<double>& breaks,
                     const std::optional<double>& limit, const SolveOptions& o) {
  HullState h;
  if (!limit) return h;
  const std::vector<double> gaps = hull_gaps(t, order, breaks, *limit);
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    h.largest = std::max(h.largest, gaps[i]);
    h.refinable = h.refinable || loose(gaps[i], breaks[i + 1] - breaks[i], o);
  }
  return h;
}

// The penalty by the optimiser's rule against the dense rule's, within
// SolveTuning::penalty_agreement (relative) or penalty_agreement_absolute.
bool penalty_rules_agree(const Refinement& r, const SolveOptions& o) {
  return std::abs(r.quadrature_penalty - r.dense_penalty) <=
         std::max(o.tuning.penalty_agreement * r.dense_penalty,
                  o.tuning.penalty_agreement_absolute);
}

double excess(const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper) {
  if (g.size() == 0) return 0.0;
  return std::max(0.0, std::max((lower - g).maxCoeff(), (g - upper).maxCoeff()));
}

bool within(const Eigen::VectorXd& g, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
            double tolerance) {
  return excess(g, lower, upper) <= tolerance;
}

}  // namespace

bool feasible(const Formulation& f, const Eigen::VectorXd& x, double tolerance) {
  Eigen::VectorXd lower, upper;
  f.constraint_bounds(lower, upper);
  return within(f.constraint_values(x), lower, upper, tolerance);
}

bool feasible_everywhere(const Formulation& f, const Eigen::VectorXd& x, double tolerance) {
  return violation(f, x) <= tolerance;
}

double violation(const Formulation& f, const Eigen::VectorXd& x) {
  Eigen::VectorXd lower, upper;
  f.all_constraint_bounds(lower, upper);
  return excess(f.all_constraint_values(x), lower, upper);
}

// The clearance rows to impose: those already imposed and those within
// SolveTuning::clearance_window of their bound at any of the points.
std::map<std::string, std::vector<char>> near_rows(const Formulation& f,
                                                   const std::vector<Eigen::VectorXd>& points,
                                                   const SolveOptions& o) {
  std::map<std::string, std::vector<char>> rows = f.discretisation().working_rows;
  Eigen::VectorXd lower, upper;
  f.all_constraint_bounds(lower, upper);
  std::vector<Eigen::VectorXd> values;
  for (const Eigen::VectorXd& x : points) values.push_back(f.all_constraint_values(x));
  for (int i = 0; i < f.all_constraints(); ++i) {
    const auto [block, row] = f.locate(i);
    const std::string& name = block->name();
    if (name.rfind("clearance ", 0) != 0) continue;
    std::vector<char>& imposed = rows[name];
    imposed.resize(static_cast<std::size_t>(block->rows()), 0);
    for (const Eigen::VectorXd& g : values)
      if (g(i) - lower(i) < o.tuning.clearance_window) imposed[static_cast<std::size_t>(row)] = 1;
  }
  return rows;
}

namespace {

// A direction whose non-negative multiple may balance the cost's gradient at a point (a
// row or a bound within reach of its bound, with the sign the bound asks for), and where
// its multiplier goes in Ipopt's grad + J' lambda - z_L + z_U = 0.
struct ActiveDirection {
  enum Kind { row, lower_bound, upper_bound } kind;
  int index;
  double sign;
};

std::vector<ActiveDirection> active_directions(const Formulation& f, const Eigen::VectorXd& x,
                                               double active) {
  const Eigen::VectorXd g = f.constraint_values(x);
  Eigen::VectorXd row_lower, row_upper, lower, upper;
  f.constraint_bounds(row_lower, row_upper);
  f.variable_bounds(lower, upper);
  std::vector<ActiveDirection> directions;
  for (int i = 0; i < f.constraints(); ++i) {
    const bool equality = row_upper(i) - row_lower(i) <= active;  // either sign
    if (equality || g(i) >= row_upper(i) - active)
      directions.push_back({ActiveDirection::row, i, 1.0});
    if (equality || g(i) <= row_lower(i) + active)
      directions.push_back({ActiveDirection::row, i, -1.0});
  }
  for (int i = 0; i < f.variables(); ++i) {
    if (x(i) <= lower(i) + active) directions.push_back({ActiveDirection::lower_bound, i, -1.0});
    if (x(i) >= upper(i) - active) directions.push_back({ActiveDirection::upper_bound, i, 1.0});
  }
  return directions;
}

// The directions as the columns of a matrix over the variables.
Eigen::MatrixXd direction_matrix(const Formulation& f, const Eigen::VectorXd& x,
                                 const std::vector<ActiveDirection>& directions) {
  const int n = f.variables();
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(f.constraints(), n);
  const Eigen::VectorXd values = f.jacobian_values(x);
  const auto& structure = f.jacobian_structure();
  for (std::size_t k = 0; k < structure.size(); ++k)
    jacobian(structure[k].row, structure[k].column) += values(static_cast<Eigen::Index>(k));
  Eigen::MatrixXd a(n, static_cast<Eigen::Index>(directions.size()));
  for (std::size_t c = 0; c < directions.size(); ++c) {
    const ActiveDirection& d = directions[c];
    if (d.kind == ActiveDirection::row)
      a.col(static_cast<Eigen::Index>(c)) = d.sign * jacobian.row(d.index).transpose();
    else
      a.col(static_cast<Eigen::Index>(c)) = d.sign * Eigen::VectorXd::Unit(n, d.index);
  }
  return a;
}

}  // namespace

bool stationary(const Formulation& f, const Eigen::VectorXd& x, double active, double tolerance,
                Duals& duals) {
  const int n = f.variables();
  Eigen::VectorXd gradient;
  f.cost(x, &gradient);
  gradient /= f.reference_time();
  const double scale = std::max(gradient.cwiseAbs().maxCoeff(), 1e-300);
  const std::vector<ActiveDirection> directions = active_directions(f, x, active);
  const Eigen::MatrixXd a = direction_matrix(f, x, directions);
  // No combination of any signs does better than least squares: when even its residual
  // is too large (its 2-norm over sqrt(n) bounds every max norm from below), no
  // non-negative one will do, and one factorisation decides.
  double free_residual = gradient.norm();
  if (a.cols() > 0)
    free_residual =
        (a * Eigen::VectorXd(a.colPivHouseholderQr().solve(-gradient)) + gradient).norm();
  if (free_residual > std::sqrt(static_cast<double>(n)) * tolerance * scale) return false;
  const NonnegativeLeastSquares fit = nonnegative_least_squares(a, -gradient);
  if (!fit.converged || (a * fit.y + gradient).cwiseAbs().maxCoeff() > tolerance * scale)
    return false;
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(f.constraints()),
                  z_lower = Eigen::VectorXd::Zero(n), z_upper = Eigen::VectorXd::Zero(n);
  for (std::size_t c = 0; c < directions.size(); ++c) {
    const ActiveDirection& d = directions[c];
    const double y = fit.y(static_cast<Eigen::Index>(c));
    if (d.kind == ActiveDirection::row) lambda(d.index) += d.sign * y;
    if (d.kind == ActiveDirection::lower_bound) z_lower(d.index) += y;
    if (d.kind == ActiveDirection::upper_bound) z_upper(d.index) += y;
  }
  duals = f.duals(lambda, z_lower, z_upper);
  return true;
}

Refinement measure(const Formulation& f, const Attempt& a, const SolveOptions& o) {
  const Discretisation& d = f.discretisation();
  Refinement r;
  r.panels = d.penalty_rule.panels();
  r.nodes = static_cast<int>(d.penalty_rule.nodes.size());
  r.cap_nodes = f.problem().max_arousal ? static_cast<int>(f.cap_nodes().size()) : 0;
  r.speed_pieces = static_cast<int>(d.speed_breaks.size()) - 1;
  r.acceleration_pieces = static_cast<int>(d.acceleration_breaks.size()) - 1;
  r.iterations = a.iterations;
  r.imposed_rows = f.constraints();
  r.all_rows = f.all_constraints();
  r.quadrature_penalty = a.cost.penalty;
  const Problem& p = f.problem();
  const HullState speed = hull_state(a.trajectory, 1, d.speed_breaks, p.max_speed_mps, o);
  const HullState acceleration =
      hull_state(a.trajectory, 2, d.acceleration_breaks, p.max_acceleration_mps2, o);
  r.speed_hull_gap = speed.largest;
  r.acceleration_hull_gap = acceleration.largest;
  r.hulls_refinable = speed.refinable || acceleration.refinable;
  if (penalty_checked(f) && p.gamma > 0.0) r.dense_penalty = f.dense_penalty(a.trajectory);
  if (penalty_checked(f) && p.max_arousal) {
    r.max_arousal = -INFINITY;
    for (const Peak& peak : arousal_peaks(f, a.trajectory, -INFINITY))
      r.max_arousal = std::max(r.max_arousal, peak.value);
  }
  return r;
}

bool penalty_agrees(const Problem& p, const Refinement& r, const SolveOptions& o) {
  return penalty_rules_agree(r, o) && (!p.max_arousal || r.max_arousal <= *p.max_arousal);
}

bool hulls_tight(const Refinement& r) {
  return !r.hulls_refinable;
}

// Splits the derivative pieces that are loose and the panels that carry the disagreement (at
// the kinks: split_at_kinks), and adds a cap node at every local maximum of f_beta above the cap.
Discretisation refined(const Formulation& f, const Attempt& a, const Refinement& r,
                       const SolveOptions& o) {
  const Problem& p = f.problem();
  Discretisation d = f.discretisation();
  d.speed_breaks = split_loose(a.trajectory, 1, d.speed_breaks, p.max_speed_mps, o);
  d.acceleration_breaks =
      split_loose(a.trajectory, 2, d.acceleration_breaks, p.max_acceleration_mps2, o);
  if (p.gamma > 0.0 && !penalty_rules_agree(r, o)) {
    const StateEvaluator states(a.trajectory);
    d.penalty_rule = split_at_kinks(d.penalty_rule, penalty_kinks(f, a.trajectory),
                                    [&](double s) { return f.penalty_integrand(states, s) > 0.0; });
  }
  if (p.max_arousal) {
    for (const Peak& peak : arousal_peaks(f, a.trajectory, *p.max_arousal))
      d.cap_peaks.push_back(peak.s);
  }
  return d;
}

void check_cap_at_endpoints(const Formulation& f) {
  const Problem& p = f.problem();
  if (!p.max_arousal) return;
  for (std::size_t h = 0; h < p.humans.size(); ++h) {
    for (const auto& [name, e] : {std::pair{"start", &p.start}, std::pair{"goal", &p.goal}}) {
      // A walking person's arousal at the goal depends on when it is reached (t_f): the
      // cap's nodes and peaks check it there.
      if (p.humans[h].moves() && e == &p.goal) continue;
      const double a = f.predicted_arousal(p.humans[h], State{e->position, e->velocity, {}, 0.0});
      if (a > *p.max_arousal) {
        io::fail_data("the arousal cap " + io::format_general(*p.max_arousal, 6) +
                      " is below the predicted arousal of human " + std::to_string(h + 1) +
                      " at the " + name + " (" + io::format_general(a, 6) +
                      "): no path can meet it");
      }
    }
  }
}

}  // namespace saferoute::plan
