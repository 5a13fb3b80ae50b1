#include "bernstein/bernstein.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace saferoute::bernstein {

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double r = 1.0;
  for (int i = 1; i <= std::min(k, n - k); ++i) r = r * (n - std::min(k, n - k) + i) / i;
  return r;
}

namespace {

// b_k^n(t) = C(n, k) t^k (1 - t)^(n - k) for k = 0..n into b[0..n]: the binomials and the
// powers of t upwards, then the powers of 1 - t downwards (no pow: a planner builds these
// matrices at every refinement and evaluates curves by the thousand). The running
// binomials are exact integers up to n = 50 at least.
void fill_basis(int n, double t, double* b) {
  double binomial_nk = 1.0, power_t = 1.0;
  for (int k = 0; k <= n; ++k) {
    b[k] = binomial_nk * power_t;
    binomial_nk = binomial_nk * (n - k) / (k + 1);
    power_t *= t;
  }
  double power_u = 1.0;
  for (int k = n; k >= 0; --k, power_u *= 1.0 - t) b[k] *= power_u;
}

Eigen::VectorXd basis_values(int n, double t) {
  Eigen::VectorXd b(n + 1);
  fill_basis(n, t, b.data());
  return b;
}

}  // namespace

Eigen::VectorXd evaluate_by_basis(const Points& points, double t) {
  const int n = static_cast<int>(points.rows()) - 1;
  constexpr int kStackPoints = 64;
  if (t == 0.0 || t == 1.0) return points.row(t == 0.0 ? 0 : n).transpose();  // exactly
  if (n + 1 > kStackPoints) return points.transpose() * basis_values(n, t);
  double b[kStackPoints];
  fill_basis(n, t, b);
  Eigen::VectorXd out(points.cols());
  for (Eigen::Index axis = 0; axis < points.cols(); ++axis) {
    const double* column = points.col(axis).data();
    double sum = 0.0;
    for (int k = 0; k <= n; ++k) sum += b[k] * column[k];
    out(axis) = sum;
  }
  return out;
}

double evaluate(const Coefficients& c, double t) {
  return evaluate(Eigen::MatrixXd(c), t)(0);
}

Eigen::MatrixXd derivative_matrix(int n) {
  if (n < 1) throw std::invalid_argument("derivative of a degree-0 polynomial");
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n + 1);
  for (int k = 0; k < n; ++k) {
    d(k, k) = -n;
    d(k, k + 1) = n;
  }
  return d;
}

Eigen::MatrixXd antiderivative_matrix(int n) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 2, n + 1);
  for (int k = 1; k <= n + 1; ++k) {
    for (int j = 0; j < k; ++j) a(k, j) = 1.0 / (n + 1);
  }
  return a;
}

double integral(const Coefficients& c) {
  return c.mean();
}

Eigen::MatrixXd elevation_matrix(int n, int r) {
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n + r + 1, n + 1);
  for (int k = 0; k <= n + r; ++k) {
    for (int j = std::max(0, k - r); j <= std::min(n, k); ++j) {
      e(k, j) = binomial(n, j) * binomial(r, k - j) / binomial(n + r, k);
    }
  }
  return e;
}

Points elevated(const Points& points, int degree) {
  const int from = static_cast<int>(points.rows()) - 1;
  return from == degree ? points : Points(elevation_matrix(from, degree - from) * points);
}

Eigen::MatrixXd piece_matrix(int degree, double a, double b) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(degree + 1, degree + 1);
  if (a > 0.0) m = split_matrices(degree, a).right;
  if (b < 1.0) m = split_matrices(degree, (b - a) / (1.0 - a)).left * m;
  return m;
}

Split split_matrices(int n, double t) {
  // Row k of the left matrix is the k-th step of de Casteljau's triangle's left edge:
  // sum_j b_j^k(t) c_j; the right edge mirrors it.
  Split s{Eigen::MatrixXd::Zero(n + 1, n + 1), Eigen::MatrixXd::Zero(n + 1, n + 1)};
  for (int k = 0; k <= n; ++k) {
    s.left.row(k).head(k + 1) = basis_values(k, t).transpose();
    s.right.row(k).tail(n - k + 1) = basis_values(n - k, t).transpose();
  }
  return s;
}

namespace {

void halves(const Coefficients& c, Coefficients& left, Coefficients& right) {
  const Eigen::Index n = c.size();
  Coefficients work = c;
  left.resize(n);
  right.resize(n);
  for (Eigen::Index level = 0; level < n; ++level) {
    left(level) = work(0);
    right(n - 1 - level) = work(n - 1 - level);
    for (Eigen::Index i = 0; i + 1 < n - level; ++i) work(i) = 0.5 * (work(i) + work(i + 1));
  }
}

}  // namespace

Minimum minimum(const Coefficients& c, double tolerance) {
  struct Piece {
    Coefficients c;
    double a, b;
  };
  Minimum best{c(0), c.minCoeff(), 0.0};
  if (c(c.size() - 1) < best.value) best = {c(c.size() - 1), best.lower, 1.0};
  // Never below what de Casteljau's rounding (a few ulps of the largest coefficient) can
  // resolve: an absolute 1e-9 is out of reach at 1e308.
  const double gap = std::max(tolerance, kMinimumRelativeTolerance * c.cwiseAbs().maxCoeff());
  std::vector<Piece> stack{{c, 0.0, 1.0}};
  double proven = INFINITY;  // the smallest lower bound among pieces not yet refined away
  for (std::size_t pieces = 0; !stack.empty(); ++pieces) {
    if (pieces == kMaxMinimumPieces) {  // give up refining: what is left still bounds
      for (const Piece& p : stack) proven = std::min(proven, p.c.minCoeff());
      break;
    }
    Piece p = std::move(stack.back());
    stack.pop_back();
    const double lower = p.c.minCoeff();
    if (lower >= best.value - gap) {
      proven = std::min(proven, lower);
      continue;
    }
    const double mid_t = 0.5 * (p.a + p.b);
    Coefficients l, r;
    halves(p.c, l, r);
    if (l(l.size() - 1) < best.value) best = {l(l.size() - 1), 0.0, mid_t};
    if (p.b - p.a < 1e-12) {  // cannot refine further
      proven = std::min(proven, lower);
      continue;
    }
    stack.push_back({std::move(l), p.a, mid_t});
    stack.push_back({std::move(r), mid_t, p.b});
  }
  best.lower = std::min(proven, best.value);
  return best;
}

NormMaximum max_norm(const Points& points) {
  const Coefficients squared = squared_distance(points, Eigen::VectorXd::Zero(points.cols()));
  const Minimum m = minimum(-squared);
  return {std::sqrt(std::max(0.0, -m.value)), std::sqrt(std::max(0.0, -m.lower))};
}

namespace {

Quadrature compute_legendre_gauss_lobatto(int count) {
  const int n = count - 1;  // nodes: the roots of (1 - x^2) P_n'(x)
  Quadrature q{Eigen::VectorXd(count), Eigen::VectorXd(count)};
  for (int i = 0; i < count; ++i) {
    // Chebyshev-Gauss-Lobatto start, then Newton on (1 - x^2) P_n'(x) written through the
    // recurrence: with P_n and P_{n-1}, (1 - x^2) P_n' = n (P_{n-1} - x P_n).
    double x = -std::cos(std::numbers::pi * i / n);
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p_prev = 1.0, p = x;
      for (int k = 2; k <= n; ++k) {
        const double next = ((2 * k - 1) * x * p - (k - 1) * p_prev) / k;
        p_prev = p;
        p = next;
      }
      if (i == 0 || i == n) break;  // the ends are exact
      // f = P_{n-1} - x P_n, f' = -(n + 1) P_n (from the Legendre equation).
      const double f = p_prev - x * p;
      const double step = f / (-(n + 1) * p);
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    double p_prev = 1.0, p = x;
    for (int k = 2; k <= n; ++k) {
      const double next = ((2 * k - 1) * x * p - (k - 1) * p_prev) / k;
      p_prev = p;
      p = next;
    }
    q.nodes(i) = x;
    q.weights(i) = 2.0 / (n * (n + 1) * p * p);
  }
  return q;
}

}  // namespace

Quadrature legendre_gauss_lobatto(int count) {
  if (count < 2) throw std::invalid_argument("LGL quadrature needs at least 2 nodes");
  // Newton on every node costs O(count^2) per call, and a planner asks for the same few
  // rules at every refinement: each thread keeps the rules it has computed.
  thread_local std::map<int, Quadrature> computed;
  auto found = computed.find(count);
  if (found == computed.end())
    found = computed.emplace(count, compute_legendre_gauss_lobatto(count)).first;
  return found->second;
}

Eigen::MatrixXd value_matrix(int n, const Eigen::VectorXd& nodes01) {
  Eigen::MatrixXd b(nodes01.size(), n + 1);
  for (Eigen::Index i = 0; i < nodes01.size(); ++i)
    b.row(i) = basis_values(n, nodes01(i)).transpose();
  return b;
}

std::vector<Eigen::Vector2d> convex_hull(const Points& points) {
  std::vector<Eigen::Vector2d> p;
  for (Eigen::Index i = 0; i < points.rows(); ++i) p.emplace_back(points(i, 0), points(i, 1));
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {  // Andrew's monotone chain: lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], q) <= 0) --k;
    hull[k++] = q;
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace saferoute::bernstein
