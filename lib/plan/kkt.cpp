#include "plan/kkt.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <deque>
#include <map>
#include <stdexcept>
#include <string>

#include "plan/dense_ldlt.hpp"

namespace saferoute::plan::kkt {
namespace {
std::uint64_t edge_key(int a, int b) {
  return static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint32_t>(b);
}
}  // namespace

Factorisation::Factorisation(int n, const std::vector<int>& rows, const std::vector<int>& columns)
    : n_(n),
      diagonal_of_(rows.size(), -1),
      edge_of_(rows.size(), -1),
      adjacent_(n),
      no_diagonal_(n, 1) {
  if (rows.size() != columns.size()) throw std::invalid_argument("kkt: rows and columns differ");
  edge_index_.reserve(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int r = rows[k], c = columns[k];
    if (r < 0 || r >= n || c < 0 || c >= n)
      throw std::invalid_argument("kkt: entry " + std::to_string(k) + " outside the matrix");
    if (r == c) {
      diagonal_of_[k] = r;
      no_diagonal_[r] = 0;
      continue;
    }
    const int a = std::min(r, c), b = std::max(r, c);
    auto [it, added] = edge_index_.emplace(edge_key(a, b), static_cast<int>(edges_.size()));
    if (added) {
      edges_.push_back({a, b});
      adjacent_[a].emplace_back(b, it->second);
      adjacent_[b].emplace_back(a, it->second);
    }
    edge_of_[k] = it->second;
  }
}

int Factorisation::edge_between(int a, int b) const {
  const auto it = edge_index_.find(edge_key(std::min(a, b), std::max(a, b)));
  return it == edge_index_.end() ? -1 : it->second;
}

Factorisation::Plan Factorisation::make_plan(const std::vector<char>& in_core) const {
  std::vector<int> degree(n_);
  for (int v = 0; v < n_; ++v) degree[v] = static_cast<int>(adjacent_[v].size());
  std::vector<char> removed(n_, 0), queued(n_, 0);
  auto later_neighbours = [&](int v) {
    std::vector<std::pair<int, int>> later;
    for (const auto& [u, e] : adjacent_[v])
      if (!removed[u]) later.emplace_back(u, e);
    return later;
  };

  // Chain nodes: those whose elimination makes no new entry, repeatedly: degree at most one
  // (a slack: a diagonal update), or two neighbours that are already adjacent (the
  // penalty's excess variable, next to its row's multiplier and t_f).
  std::vector<Pivot> chain;
  std::deque<int> queue;
  auto consider = [&](int v) {
    if (in_core[v] || queued[v] || degree[v] > 2) return;
    if (degree[v] == 2) {
      const auto later = later_neighbours(v);
      if (edge_between(later[0].first, later[1].first) < 0) return;
    }
    queue.push_back(v);
    queued[v] = 1;
  };
  for (int v = 0; v < n_; ++v) consider(v);
  while (!queue.empty()) {
    Pivot pivot;
    pivot.node = queue.front();
    queue.pop_front();
    removed[pivot.node] = 1;
    pivot.later = later_neighbours(pivot.node);
    if (pivot.later.size() == 2)
      pivot.fill_edge = edge_between(pivot.later[0].first, pivot.later[1].first);
    for (const auto& [u, e] : pivot.later) {
      --degree[u];
      consider(u);
    }
    chain.push_back(std::move(pivot));
  }

  // An independent set of the rest, least degree first: each member's fill lands in the
  // core only.
  std::vector<int> order;
  for (int v = 0; v < n_; ++v)
    if (!removed[v] && !in_core[v]) order.push_back(v);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return degree[a] < degree[b]; });
  std::vector<char> blocked(n_, 0);
  std::vector<int> independent_pivot(n_, -1);
  std::vector<Pivot> independent;
  for (int v : order) {
    if (blocked[v]) continue;
    for (const auto& [u, e] : adjacent_[v]) blocked[u] = 1;
    independent_pivot[v] = static_cast<int>(independent.size());
    Pivot pivot;
    pivot.node = v;
    pivot.later = later_neighbours(v);
    independent.push_back(std::move(pivot));
  }

  // A chain node that hangs on a member of the independent set alone becomes its 2x2
  // pivot partner.
  Plan plan;
  for (Pivot& pivot : chain) {
    const int v = pivot.node;
    if (adjacent_[v].size() == 1) {
      const auto [u, e] = adjacent_[v].front();
      const int i = independent_pivot[u];
      if (i >= 0 && independent[i].leaf < 0) {
        independent[i].leaf = v;
        independent[i].leaf_edge = e;
        continue;
      }
    }
    plan.pivots.push_back(std::move(pivot));
  }
  plan.chain_count = static_cast<int>(plan.pivots.size());
  for (Pivot& pivot : independent) plan.pivots.push_back(std::move(pivot));

  plan.core_position.assign(n_, -1);
  for (int v = 0; v < n_; ++v)
    if (!removed[v] && independent_pivot[v] < 0) {
      plan.core_position[v] = static_cast<int>(plan.core.size());
      plan.core.push_back(v);
    }
  for (std::size_t e = 0; e < edges_.size(); ++e)
    if (plan.core_position[edges_[e].a] >= 0 && plan.core_position[edges_[e].b] >= 0)
      plan.core_edges.push_back(static_cast<int>(e));
  std::vector<char> touches(plan.core.size(), 0);
  for (std::size_t i = plan.chain_count; i < plan.pivots.size(); ++i)
    for (const auto& [u, e] : plan.pivots[i].later) touches[plan.core_position[u]] = 1;
  plan.touched_index.assign(plan.core.size(), -1);
  for (std::size_t p = 0; p < touches.size(); ++p)
    if (touches[p]) {
      plan.touched_index[p] = static_cast<int>(plan.touched.size());
      plan.touched.push_back(static_cast<int>(p));
    }
  return plan;
}

namespace {

// The entry of a pivot's inverse that scales its node's row in the core's update.
double inverse_entry(const Factorisation::Pivot& pivot) {
  return pivot.leaf < 0 ? pivot.p : pivot.r;
}

}  // namespace

bool Factorisation::set_pivot(Pivot& pivot, const std::vector<double>& diagonal,
                              double pivot_threshold) const {
  double largest = 0.0;  // of the node's row
  for (const auto& [u, e] : pivot.later) largest = std::max(largest, std::abs(off_[e]));
  if (pivot.leaf < 0) {
    pivot.a = diagonal[pivot.node];
    if (!std::isfinite(pivot.a) || pivot.a == 0.0 || std::abs(pivot.a) <= pivot_threshold * largest)
      return false;
    pivot.p = 1.0 / pivot.a;
    return true;
  }
  // The 2x2 block [the leaf's diagonal, the coupling; the coupling, the node's diagonal].
  pivot.a = diagonal[pivot.leaf];
  pivot.b = off_[pivot.leaf_edge];
  pivot.c = diagonal[pivot.node];
  const double det = pivot.a * pivot.c - pivot.b * pivot.b;
  const double size = std::abs(pivot.a * pivot.c) + pivot.b * pivot.b;
  if (!std::isfinite(det) || std::abs(det) <= pivot_threshold * size) return false;
  pivot.p = pivot.c / det;
  pivot.q = -pivot.b / det;
  pivot.r = pivot.a / det;
  // As for a 1x1 pivot: the node's entry of the inverse (the inverse of its effective
  // pivot) against its row. An active inequality (D_s large) fails it and stays in the
  // core: its update D_s J_i' J_i would swamp the Hessian in the condensed matrix.
  return std::abs(pivot.r) * largest * pivot_threshold < 1.0;
}

bool Factorisation::eliminate(Plan& plan, const double* values, double pivot_threshold,
                              std::vector<char>& in_core) {
  std::vector<double> diagonal(n_, 0.0);
  off_.assign(edges_.size(), 0.0);
  for (std::size_t k = 0; k < diagonal_of_.size(); ++k) {
    if (diagonal_of_[k] >= 0)
      diagonal[diagonal_of_[k]] += values[k];
    else
      off_[edge_of_[k]] += values[k];
  }
  // Threshold pivoting: the pivot against the largest entry of its row. A pivot that
  // fails moves its nodes to the core.
  auto pivot_ok = [&](Pivot& pivot) {
    if (set_pivot(pivot, diagonal, pivot_threshold)) return true;
    in_core[pivot.node] = 1;
    if (pivot.leaf >= 0) in_core[pivot.leaf] = 1;
    return false;
  };

  // A chain pivot that fails is skipped and the rest are still tested (on diagonals that
  // lack its update): every failure of the round goes to the core at once. Stopping at the
  // first made a plan per failing pivot, and near convergence, with hundreds of active
  // rows, hundreds of plans per factorisation (80 ms an iteration on a random scene).
  bool all_ok = true;
  for (int i = 0; i < plan.chain_count; ++i) {
    Pivot& pivot = plan.pivots[i];
    if (!pivot_ok(pivot)) {
      all_ok = false;
      continue;
    }
    for (const auto& [u, e] : pivot.later) diagonal[u] -= off_[e] * off_[e] * pivot.p;
    if (pivot.fill_edge >= 0)
      off_[pivot.fill_edge] -= off_[pivot.later[0].second] * off_[pivot.later[1].second] * pivot.p;
  }
  // The independent set's pivots do not change one another: test them all at once.
  for (std::size_t i = plan.chain_count; i < plan.pivots.size(); ++i)
    all_ok = pivot_ok(plan.pivots[i]) && all_ok;
  if (!all_ok) return false;

  const int m = static_cast<int>(plan.core.size());
  Eigen::MatrixXd core = Eigen::MatrixXd::Zero(m, m);  // the lower triangle
  for (int p = 0; p < m; ++p) core(p, p) = diagonal[plan.core[p]];
  for (int e : plan.core_edges) {
    const int p = plan.core_position[edges_[e].a], q = plan.core_position[edges_[e].b];
    core(std::max(p, q), std::min(p, q)) = off_[e];
  }
  // The independent set's update, core -= B' D^-1 B (D^-1: the node's entry of each
  // pivot's inverse), as two symmetric rank updates (positive and negative entries of
  // D^-1) on the core nodes that the set touches.
  const int touched = static_cast<int>(plan.touched.size());
  int positives = 0;
  for (std::size_t i = plan.chain_count; i < plan.pivots.size(); ++i)
    positives += inverse_entry(plan.pivots[i]) > 0.0;
  const int independent = static_cast<int>(plan.pivots.size()) - plan.chain_count;
  Eigen::MatrixXd up = Eigen::MatrixXd::Zero(touched, positives);
  Eigen::MatrixXd down = Eigen::MatrixXd::Zero(touched, independent - positives);
  int next_up = 0, next_down = 0;
  for (std::size_t i = plan.chain_count; i < plan.pivots.size(); ++i) {
    const Pivot& pivot = plan.pivots[i];
    const double v = inverse_entry(pivot), root = std::sqrt(std::abs(v));
    Eigen::MatrixXd& side = v > 0.0 ? up : down;
    const int column = v > 0.0 ? next_up++ : next_down++;
    for (const auto& [u, e] : pivot.later)
      side(plan.touched_index[plan.core_position[u]], column) = root * off_[e];
  }
  Eigen::MatrixXd update = Eigen::MatrixXd::Zero(touched, touched);
  // (Eigen's product heuristics divide by the sizes: empty factors are skipped.)
  if (touched > 0 && up.cols() > 0) update.selfadjointView<Eigen::Lower>().rankUpdate(up, 1.0);
  if (touched > 0 && down.cols() > 0) update.selfadjointView<Eigen::Lower>().rankUpdate(down, -1.0);
  for (int b = 0; b < touched; ++b)
    for (int a = b; a < touched; ++a) {
      const int p = plan.touched[a], q = plan.touched[b];
      core(std::max(p, q), std::min(p, q)) -= update(a, b);
    }
  core_.factor(std::move(core));
  return true;
}

namespace {

// Adds the eigenvalue signs of the symmetric block [a b; b c] (b, c unused for a 1x1 block).
// Only an exact zero counts as zero, as in MA27 (whose zero-pivot tolerance is 0 unless
// set): with Ipopt's regularisation growing to 1e20, any relative tolerance would call the
// correctly regularised matrices singular.
void count_inertia(double a, double b, double c, bool two_by_two, int& negative,
                   int& rank_deficit) {
  const double mean = two_by_two ? 0.5 * (a + c) : a;
  const double radius = two_by_two ? std::hypot(0.5 * (a - c), b) : 0.0;
  for (double eigenvalue : {mean - radius, mean + radius}) {
    if (eigenvalue == 0.0 || !std::isfinite(eigenvalue))
      ++rank_deficit;
    else if (eigenvalue < 0.0)
      ++negative;
    if (!two_by_two) break;
  }
}

}  // namespace

Factorisation::Status Factorisation::factorise(const double* values, double pivot_threshold) {
  std::vector<char> in_core = no_diagonal_;
  for (;;) {
    auto found = plans_.find(in_core);
    if (found == plans_.end()) {
      if (plans_.size() >= kMaxPlans) plans_.clear();
      found = plans_.emplace(in_core, make_plan(in_core)).first;
      ++plans_made_;
    }
    plan_ = &found->second;
    if (eliminate(found->second, values, pivot_threshold, in_core)) break;
  }

  negative_ = 0;
  int deficit = 0;
  for (const Pivot& pivot : plan_->pivots)
    count_inertia(pivot.a, pivot.b, pivot.c, pivot.leaf >= 0, negative_, deficit);

  for (const DenseLdlt::Block& block : core_.blocks())
    count_inertia(block.a, block.b, block.c, block.two_by_two, negative_, deficit);
  rank_ = n_ - deficit;
  return deficit == 0 ? Status::ok : Status::singular;
}

void Factorisation::solve(double* x) const {
  // Forward: x_later -= B P^-1 x_pivot (only the node's row of B is nonzero).
  for (const Pivot& pivot : plan_->pivots) {
    const double w = pivot.leaf < 0 ? pivot.p * x[pivot.node]
                                    : pivot.q * x[pivot.leaf] + pivot.r * x[pivot.node];
    for (const auto& [u, e] : pivot.later) x[u] -= off_[e] * w;
  }
  const int m = core_size();
  if (m > 0) {
    Eigen::VectorXd core(m);
    for (int p = 0; p < m; ++p) core(p) = x[plan_->core[p]];
    core_.solve(core);
    for (int p = 0; p < m; ++p) x[plan_->core[p]] = core(p);
  }
  // Backward: x_pivot = P^-1 (x_pivot - B' x_later).
  for (auto it = plan_->pivots.rbegin(); it != plan_->pivots.rend(); ++it) {
    double t = x[it->node];
    for (const auto& [u, e] : it->later) t -= off_[e] * x[u];
    if (it->leaf < 0) {
      x[it->node] = it->p * t;
    } else {
      const double s = x[it->leaf];
      x[it->leaf] = it->p * s + it->q * t;
      x[it->node] = it->q * s + it->r * t;
    }
  }
}

}  // namespace saferoute::plan::kkt
