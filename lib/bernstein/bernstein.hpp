// Bernstein polynomials on [0, 1]: p(t) = sum_k c_k b_k^n(t), b_k^n(t) = C(n, k) (1 - t)^(n-k) t^k.
// A curve's control points are the rows of a matrix (one column per dimension); every
// operation that is linear in the control points is also given as a matrix, so that an
// optimiser can apply it to control points of any scalar type (e.g. autodiff). The curve
// lies in the convex hull of its control points: bounds on the coefficients bound the
// whole continuous curve, which is what the planner's guarantees rest on.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <vector>

namespace saferoute::bernstein {

// Control points (n + 1) x dimension, and coefficient vectors (n + 1) of a scalar one.
using Points = Eigen::MatrixXd;
using Coefficients = Eigen::VectorXd;

double binomial(int n, int k);

// De Casteljau's algorithm: the curve at t (numerically stable for any t in [0, 1]).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 1, Eigen::Dynamic> evaluate(
    const Eigen::MatrixBase<Derived>& points, double t) {
  using Scalar = typename Derived::Scalar;
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> work = points;
  for (Eigen::Index level = work.rows() - 1; level > 0; --level) {
    for (Eigen::Index i = 0; i < level; ++i) {
      work.row(i) = (1.0 - t) * work.row(i) + t * work.row(i + 1);
    }
  }
  return work.row(0);
}
double evaluate(const Coefficients& c, double t);
// The same curve at t as sum_k b_k^n(t) P_k, the basis values by running products of t and
// 1 - t: O(n) per axis against de Casteljau's O(n^2), for evaluations by the thousand.
// Every weight is non-negative, so the rounding error stays within a few ulps of
// max |P_k| as de Casteljau's does (tested to degree 60).
Eigen::VectorXd evaluate_by_basis(const Points& points, double t);

// The n x (n + 1) matrix D with derivative control points = D * points (degree n - 1):
// n (c_{k+1} - c_k). In time units, divide by the duration t_f.
Eigen::MatrixXd derivative_matrix(int degree);
// The (n + 2) x (n + 1) matrix of the antiderivative that is 0 at t = 0 (degree n + 1).
Eigen::MatrixXd antiderivative_matrix(int degree);
// The integral over [0, 1]: the mean of the coefficients.
double integral(const Coefficients& c);

// The (n + r + 1) x (n + 1) matrix that raises the degree from n to n + r (same curve).
Eigen::MatrixXd elevation_matrix(int degree, int by);
// The same curve's control points at `degree` (at least the curve's own).
Points elevated(const Points& points, int degree);

// The two (n + 1) x (n + 1) matrices whose products with the control points are the
// control points of the curve on [0, t] and on [t, 1], each reparametrised to [0, 1].
struct Split {
  Eigen::MatrixXd left, right;
};
Split split_matrices(int degree, double t);
// The (n + 1) x (n + 1) matrix whose product with the control points is the control points
// of the curve on [a, b] (0 <= a < b <= 1), reparametrised to [0, 1].
Eigen::MatrixXd piece_matrix(int degree, double a, double b);

// The product of two scalar Bernstein polynomials (Farouki's formula, any two degrees):
// degree m + n, c_k = sum_{i+j=k} C(m,i) C(n,j) / C(m+n,k) a_i b_j.
template <typename DerivedA, typename DerivedB>
Eigen::Matrix<typename DerivedA::Scalar, Eigen::Dynamic, 1> product(
    const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b) {
  using Scalar = typename DerivedA::Scalar;
  const int m = static_cast<int>(a.size()) - 1, n = static_cast<int>(b.size()) - 1;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> c =
      Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(m + n + 1);
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j <= n; ++j) {
      c(i + j) += (binomial(m, i) * binomial(n, j) / binomial(m + n, i + j)) * a(i) * b(j);
    }
  }
  return c;
}

// |p(t) - q|^2 as a scalar Bernstein polynomial of degree 2n (q = 0: the squared norm).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, Eigen::Dynamic, 1> squared_distance(
    const Eigen::MatrixBase<Derived>& points, const Eigen::VectorXd& q) {
  using Scalar = typename Derived::Scalar;
  const Eigen::Index n = points.rows() - 1;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> sum =
      Eigen::Matrix<Scalar, Eigen::Dynamic, 1>::Zero(2 * n + 1);
  for (Eigen::Index d = 0; d < points.cols(); ++d) {
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1> shifted = points.col(d).array() - q(d);
    sum += product(shifted, shifted);
  }
  return sum;
}

// The exact minimum of a scalar polynomial on [0, 1] by branch and bound on de Casteljau
// subdivision: the coefficients bound each piece from below (convex hull), its end values
// from above. Stops when the bounds are within `tolerance`, or kMinimumRelativeTolerance
// times the largest |coefficient| if that is more (an absolute 1e-9 cannot be met at
// 1e308), or after kMaxMinimumPieces pieces; `lower` stays a proven bound either way.
inline constexpr double kMinimumRelativeTolerance = 1e-14;
inline constexpr std::size_t kMaxMinimumPieces = 100000;
struct Minimum {
  double value;  // an upper bound within tolerance of the true minimum
  double lower;  // a proven lower bound
  double t;      // where `value` is attained
};
Minimum minimum(const Coefficients& c, double tolerance = 1e-9);
// The largest |curve(t)| on [0, 1], from the minimum of minus its squared norm.
struct NormMaximum {
  double value;  // attained, within tolerance of the true maximum
  double upper;  // a proven upper bound
};
NormMaximum max_norm(const Points& points);

// Legendre-Gauss-Lobatto nodes on [-1, 1] (ascending, both ends included) and weights:
// the quadrature with M nodes is exact for polynomials of degree <= 2M - 3.
struct Quadrature {
  Eigen::VectorXd nodes, weights;
};
Quadrature legendre_gauss_lobatto(int count);

// The (nodes x (n + 1)) matrix B with curve values at the nodes = B * points; nodes in
// [0, 1] (map LGL nodes x by (x + 1) / 2). The forward map only: its inverse grows like 2^n.
Eigen::MatrixXd value_matrix(int degree, const Eigen::VectorXd& nodes01);

// The convex hull of 2-D points (counter-clockwise, no repeated or collinear vertices).
std::vector<Eigen::Vector2d> convex_hull(const Points& points);

}  // namespace saferoute::bernstein
