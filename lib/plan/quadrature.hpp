// Quadrature rules on the normalised time s in [0, 1]: the optimiser's composite
// Legendre-Gauss-Lobatto rule, which the solver refines where the penalty's integrand is
// active, and an independent adaptive Gauss-Kronrod rule that checks it.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

namespace saferoute::plan {

// Nodes (ascending, in [0, 1]) and weights summing to 1, of a composite rule on panels.
struct Rule {
  Eigen::VectorXd nodes, weights;
  std::vector<double> breaks;    // the panels' ends, from 0 to 1
  std::vector<int> panel_nodes;  // the nodes of each panel, its ends included
  int panels() const { return static_cast<int>(breaks.size()) - 1; }
};

// LGL with panel_nodes[i] >= 2 nodes on panel [breaks[i], breaks[i + 1]]; nodes shared by
// neighbouring panels are merged (their weights add). breaks: ascending, from 0 to 1.
Rule composite_lgl(const std::vector<double>& breaks, const std::vector<int>& panel_nodes);
// The same number of nodes on every panel.
Rule composite_lgl(const std::vector<double>& breaks, int nodes_per_panel);

// The integral of f over [a, b] by Gauss-Kronrod 7-15 on adaptive bisection of
// `initial_panels` equal panels (which also keep a narrow bump from hiding between the
// first nodes), to an error estimate of max(relative * |integral|, absolute); no panel is
// bisected more than max_depth times.
struct GaussKronrodOptions {
  double relative = 1e-8;
  double absolute = 1e-14;
  int initial_panels = 32;
  int max_depth = 30;
  // A bound on the work whatever the integrand (rounding noise above the tolerance would
  // otherwise bisect every panel to max_depth): panels stop splitting after this many
  // evaluations of f, and their error estimates still count.
  int max_evaluations = 1000000;
};
struct Adaptive {
  double value = 0.0;
  double error = 0.0;   // the sum of the panels' Gauss-Kronrod error estimates
  int evaluations = 0;  // calls of f
};
Adaptive gauss_kronrod(const std::function<double(double)>& f, double a, double b,
                       const GaussKronrodOptions& options = {});

}  // namespace saferoute::plan
