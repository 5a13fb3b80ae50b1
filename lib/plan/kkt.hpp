// A symmetric indefinite LDL' factorisation for the KKT systems of Ipopt on the planning
// problem, with the inertia that Ipopt's step computation needs.
//
// Why not MUMPS: the planner's augmented systems are small (tens of variables, hundreds of
// constraint rows) and dense in the variables: every speed, acceleration and clearance row
// couples all control points. MUMPS factors them as one dense front of variables and
// multipliers together, and Debian's MUMPS 5.5 adds about a millisecond of bookkeeping per
// call; on the planner's problems it spent 95% of the solve time.
//
// The structure the solver exploits: Ipopt's augmented matrix
//     [ W + D_x   0     J_c'   J_d' ]
//     [ 0         D_s   0      -I   ]
//     [ J_c       0     -d_c   0    ]
//     [ J_d       -I    0      -d_c ]
// has slack nodes of degree one, and inequality multipliers adjacent only to variables.
// Eliminating the chain nodes (degree <= 1, or two neighbours already adjacent,
// repeatedly: no new entries), then an independent set of the rest, in ascending degree,
// leaves a small dense core (the variables and the equality multipliers) that takes every
// update; the core is factored by Bunch and Kaufman's method (plan/dense_ldlt.hpp). This is
// the condensed system W + J' S J of interior-point methods,
// written as an exact LDL' so that the inertia comes with it.
//
// Pivoting: a 1x1 pivot d of an eliminated node is accepted when |d| > u * max |a_jv| over
// its row (u, the threshold, is Ipopt's ma27_pivtol). A chain node whose only neighbour is
// eliminated in the independent set is eliminated with it as a 2x2 pivot: a slack and its
// multiplier, [D_s -1; -1 -d_c], whose determinant is below -1 however small D_s gets near
// convergence (two 1x1 pivots would divide by D_s). A pivot that fails puts its nodes in
// the core and the elimination starts again (the pivots of the independent set are all
// tested before the core is formed, so a retry costs little: the equality multipliers,
// whose diagonal is zero unless Ipopt regularises, fail on every factorisation).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include "plan/dense_ldlt.hpp"

namespace saferoute::plan::kkt {

class Factorisation {
 public:
  // The structure: `rows[k]`, `columns[k]` (0-based) of the k-th value; either triangle,
  // duplicates are summed. Throws std::invalid_argument on an index outside 0 .. n - 1.
  Factorisation(int n, const std::vector<int>& rows, const std::vector<int>& columns);

  enum class Status { ok, singular };
  // Factors the matrix whose values are `values[k]` (in the structure's order).
  Status factorise(const double* values, double pivot_threshold);
  // Valid after factorise: the eigenvalue signs of the matrix (Sylvester's law of inertia).
  int negative_eigenvalues() const { return negative_; }
  int rank() const { return rank_; }
  // Solves A x = b in place (after a successful factorise).
  void solve(double* b) const;

  int dimension() const { return n_; }
  int core_size() const { return plan_ ? static_cast<int>(plan_->core.size()) : 0; }
  // How many elimination plans have been made (each pivot failure that changes the core
  // makes one): a measure of the factorisations' overhead.
  int plans_made() const { return plans_made_; }

  // One pivot of the elimination: a node, or a chain node and the node it hangs on.
  struct Pivot {
    int node = -1;
    int leaf = -1, leaf_edge = -1;  // a 2x2 pivot's chain node and the edge to `node`
    int fill_edge = -1;             // a chain node's: the edge between its two neighbours
    // The neighbours of `node` eliminated later or in the core, and the edges to them (a
    // chain node has at most two; the independent set's are all in the core).
    std::vector<std::pair<int, int>> later;
    // The pivot block [a b; b c] (a 1x1 pivot: a only) and its inverse [p q; q r].
    double a = 0.0, b = 0.0, c = 0.0, p = 0.0, q = 0.0, r = 0.0;
  };

 private:
  struct Edge {
    int a, b;  // the two nodes, a < b
  };

  // The order of elimination for a set of nodes kept in the core: chain pivots, then the
  // independent set's, then the dense core.
  struct Plan {
    std::vector<Pivot> pivots;
    int chain_count = 0;             // how many of the pivots are chain nodes
    std::vector<int> core;           // nodes of the core
    std::vector<int> core_position;  // per node: its index in the core, or -1
    std::vector<int> touched;        // core indices in the independent set's rows
    std::vector<int> touched_index;  // per core index: its place in `touched`, or -1
    std::vector<int> core_edges;     // the edges between two core nodes
  };
  Plan make_plan(const std::vector<char>& in_core) const;
  int edge_between(int a, int b) const;  // -1 where none
  // Sets the pivot's block and inverse from the current diagonal; false if it fails.
  bool set_pivot(Pivot& pivot, const std::vector<double>& diagonal, double pivot_threshold) const;
  // One attempt at the numbers by `plan`; false when pivots failed (added to `in_core`).
  bool eliminate(Plan& plan, const double* values, double pivot_threshold,
                 std::vector<char>& in_core);

  int n_;
  std::vector<int> diagonal_of_;  // per value: its node if on the diagonal, else -1
  std::vector<int> edge_of_;      // per value: its edge if off the diagonal, else -1
  std::vector<Edge> edges_;
  std::vector<std::vector<std::pair<int, int>>> adjacent_;  // per node: (neighbour, edge)
  std::unordered_map<std::uint64_t, int> edge_index_;       // a << 32 | b, a < b: the edge
  std::vector<char> no_diagonal_;                           // nodes that can never be a 1x1 pivot
  // Plans by the nodes they keep in the core (the equality multipliers' zero pivots fail
  // on every factorisation: their plan is made once); at most kMaxPlans are kept.
  static constexpr std::size_t kMaxPlans = 32;
  std::map<std::vector<char>, Plan> plans_;
  const Plan* plan_ = nullptr;  // of the last factorisation
  int plans_made_ = 0;

  // The numbers.
  std::vector<double> off_;  // per edge: the value
  DenseLdlt core_;           // the core's Bunch-Kaufman factorisation
  int negative_ = 0, rank_ = 0;
};

}  // namespace saferoute::plan::kkt
