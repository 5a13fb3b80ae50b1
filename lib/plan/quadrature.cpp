#include "plan/quadrature.hpp"

#include <cmath>

#include "bernstein/bernstein.hpp"

namespace saferoute::plan {

Rule composite_lgl(const std::vector<double>& breaks, const std::vector<int>& panel_nodes) {
  const int panels = static_cast<int>(breaks.size()) - 1;
  int count = 1;
  for (int p = 0; p < panels; ++p) count += panel_nodes[static_cast<std::size_t>(p)] - 1;
  Rule r{Eigen::VectorXd::Zero(count), Eigen::VectorXd::Zero(count), breaks, panel_nodes};
  int first = 0;  // the index of the panel's first node
  for (int p = 0; p < panels; ++p) {
    const int n = panel_nodes[static_cast<std::size_t>(p)];
    const bernstein::Quadrature q = bernstein::legendre_gauss_lobatto(n);
    const double a = breaks[static_cast<std::size_t>(p)];
    const double width = breaks[static_cast<std::size_t>(p) + 1] - a;
    for (int i = 0; i < n; ++i) {
      r.nodes(first + i) = a + width * (q.nodes(i) + 1.0) / 2.0;
      r.weights(first + i) += width * q.weights(i) / 2.0;
    }
    first += n - 1;
  }
  r.nodes(count - 1) = breaks.back();  // exactly, whatever the rounding of the last panel
  return r;
}

Rule composite_lgl(const std::vector<double>& breaks, int nodes_per_panel) {
  return composite_lgl(breaks, std::vector<int>(breaks.size() - 1, nodes_per_panel));
}

namespace {

// Gauss-Kronrod 7-15 on [-1, 1]: the Kronrod nodes (positive half, the centre last), their
// weights, and the 7-point Gauss weights of the odd-indexed nodes and the centre.
constexpr double kKronrodNodes[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double kKronrodWeights[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kGaussWeights[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct Panel {
  double kronrod, error;
};

Panel gauss_kronrod_panel(const std::function<double(double)>& f, double a, double b,
                          int& evaluations) {
  const double centre = (a + b) / 2.0, half = (b - a) / 2.0;
  const double fc = f(centre);
  double kronrod = kKronrodWeights[7] * fc, gauss = kGaussWeights[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double sum = f(centre - half * kKronrodNodes[i]) + f(centre + half * kKronrodNodes[i]);
    kronrod += kKronrodWeights[i] * sum;
    if (i % 2 == 1) gauss += kGaussWeights[i / 2] * sum;
  }
  evaluations += 15;
  return {half * kronrod, std::abs(half * (kronrod - gauss))};
}

void bisect(const std::function<double(double)>& f, double a, double b, const Panel& p,
            double tolerance, int depth, int max_evaluations, Adaptive& out) {
  if (p.error <= tolerance || depth == 0 || out.evaluations >= max_evaluations) {
    out.value += p.kronrod;
    out.error += p.error;
    return;
  }
  const double middle = (a + b) / 2.0;
  const Panel left = gauss_kronrod_panel(f, a, middle, out.evaluations);
  const Panel right = gauss_kronrod_panel(f, middle, b, out.evaluations);
  bisect(f, a, middle, left, tolerance / 2.0, depth - 1, max_evaluations, out);
  bisect(f, middle, b, right, tolerance / 2.0, depth - 1, max_evaluations, out);
}

}  // namespace

Adaptive gauss_kronrod(const std::function<double(double)>& f, double a, double b,
                       const GaussKronrodOptions& options) {
  // The first panels set the scale of the relative tolerance; each then gets its share and
  // passes halves of it to its halves, so the error estimates add up to at most the whole.
  Adaptive out;
  std::vector<Panel> panels;
  double scale = 0.0;
  const int count = std::max(1, options.initial_panels);
  const double width = (b - a) / count;
  for (int i = 0; i < count; ++i) {
    panels.push_back(gauss_kronrod_panel(f, a + i * width, a + (i + 1) * width, out.evaluations));
    scale += panels.back().kronrod;
  }
  const double tolerance = std::max(options.relative * std::abs(scale), options.absolute) / count;
  for (int i = 0; i < count; ++i) {
    bisect(f, a + i * width, a + (i + 1) * width, panels[static_cast<std::size_t>(i)], tolerance,
           options.max_depth, options.max_evaluations, out);
  }
  return out;
}

}  // namespace saferoute::plan
