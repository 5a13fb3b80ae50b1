#include <catch2/catch.hpp>
#include <cmath>

#include "bernstein/bernstein.hpp"
#include "random/random.hpp"

using namespace saferoute;
using namespace saferoute::bernstein;

namespace {

Points random_points(Rng& rng, int degree, int dimension) {
  Points p(degree + 1, dimension);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = rng.uniform(-5.0, 5.0);
  return p;
}

// The polynomial in power form, evaluated directly, as an independent reference.
double power_form(const Coefficients& c, double t) {
  const int n = static_cast<int>(c.size()) - 1;
  double sum = 0.0;
  for (int k = 0; k <= n; ++k)
    sum += c(k) * binomial(n, k) * std::pow(1 - t, n - k) * std::pow(t, k);
  return sum;
}

bool inside_convex_polygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q,
                           double tol) {
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const double cross = (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x());
    if (cross < -tol * (b - a).norm()) return false;  // right of a counter-clockwise edge
  }
  return true;
}

}  // namespace

TEST_CASE("a curve stays inside the convex hull of its control points", "[bernstein]") {
  Rng rng(1);
  for (int trial = 0; trial < 30; ++trial) {
    const Points p = random_points(rng, 3 + trial % 10, 2);
    const auto hull = convex_hull(p);
    for (int i = 0; i <= 1000; ++i) {
      const auto x = evaluate(p, i / 1000.0);
      CHECK(inside_convex_polygon(hull, Eigen::Vector2d(x(0), x(1)), 1e-9));
    }
  }
}

TEST_CASE("de Casteljau agrees with the power form; the ends are the end points", "[bernstein]") {
  Rng rng(2);
  const Points p = random_points(rng, 12, 1);
  for (double t : {0.0, 0.1, 0.37, 0.5, 0.99, 1.0})
    CHECK(evaluate(p, t)(0) == Approx(power_form(p.col(0), t)).margin(1e-10));
  CHECK(evaluate(p, 0.0)(0) == p(0, 0));
  CHECK(evaluate(p, 1.0)(0) == p(12, 0));
}

TEST_CASE("split halves reproduce the curve", "[bernstein]") {
  Rng rng(3);
  const Points p = random_points(rng, 9, 3);
  for (double at : {0.5, 0.23}) {
    const Split s = split_matrices(9, at);
    const Points left = s.left * p, right = s.right * p;
    for (int i = 0; i <= 50; ++i) {
      const double u = i / 50.0;
      CHECK((evaluate(left, u) - evaluate(p, at * u)).norm() < 1e-10);
      CHECK((evaluate(right, u) - evaluate(p, at + (1 - at) * u)).norm() < 1e-10);
    }
  }
}

TEST_CASE("degree elevation leaves the curve unchanged", "[bernstein]") {
  Rng rng(4);
  const Points p = random_points(rng, 6, 2);
  const Points e = elevation_matrix(6, 5) * p;
  REQUIRE(e.rows() == 12);
  for (int i = 0; i <= 40; ++i)
    CHECK((evaluate(e, i / 40.0) - evaluate(p, i / 40.0)).norm() < 1e-11);
  // Elevation tightens the hull: the coefficient range shrinks towards the curve's.
  CHECK(e.col(0).maxCoeff() <= p.col(0).maxCoeff() + 1e-12);
  CHECK(elevated(p, 11) == e);
  CHECK(elevated(p, 6) == p);
}

TEST_CASE("derivatives, antiderivatives and products match pointwise values", "[bernstein]") {
  Rng rng(5);
  const Coefficients a = random_points(rng, 7, 1).col(0), b = random_points(rng, 4, 1).col(0);
  const Coefficients da = derivative_matrix(7) * a;
  const Coefficients ia = antiderivative_matrix(7) * a;
  const Coefficients ab = product(a, b);
  REQUIRE(ab.size() == 12);
  for (int i = 0; i <= 20; ++i) {
    const double t = i / 20.0, h = 1e-6;
    const double numeric =
        (power_form(a, std::min(1.0, t + h)) - power_form(a, std::max(0.0, t - h))) /
        (std::min(1.0, t + h) - std::max(0.0, t - h));
    CHECK(evaluate(da, t) == Approx(numeric).margin(1e-5));
    CHECK(evaluate(ab, t) == Approx(power_form(a, t) * power_form(b, t)).margin(1e-10));
    // d/dt of the antiderivative is the polynomial itself.
    CHECK(evaluate(Coefficients(derivative_matrix(8) * ia), t) ==
          Approx(evaluate(a, t)).margin(1e-10));
  }
  CHECK(evaluate(ia, 0.0) == 0.0);
  CHECK(evaluate(ia, 1.0) == Approx(integral(a)).epsilon(1e-12));
}

TEST_CASE("squared distance to a point as a Bernstein polynomial", "[bernstein]") {
  Rng rng(6);
  const Points p = random_points(rng, 5, 3);
  const Eigen::Vector3d q(1.0, -2.0, 0.5);
  const Coefficients d2 = squared_distance(p, q);
  REQUIRE(d2.size() == 11);
  for (int i = 0; i <= 30; ++i) {
    const double t = i / 30.0;
    CHECK(evaluate(d2, t) == Approx((evaluate(p, t).transpose() - q).squaredNorm()).epsilon(1e-12));
  }
  CHECK(d2.minCoeff() <= (evaluate(p, 0.3).transpose() - q).squaredNorm());  // a lower bound
}

TEST_CASE("the exact minimum by subdivision", "[bernstein]") {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Coefficients c = random_points(rng, 8, 1).col(0);
    const Minimum m = minimum(c, 1e-10);
    double dense = INFINITY;
    for (int i = 0; i <= 200000; ++i) dense = std::min(dense, evaluate(c, i / 200000.0));
    CHECK(m.lower <= dense + 1e-12);
    CHECK(m.value >= m.lower);
    CHECK(m.value - m.lower <= 1e-9);
    CHECK(m.value == Approx(dense).margin(1e-7));  // dense sampling overestimates slightly
    CHECK(evaluate(c, m.t) == Approx(m.value).margin(1e-12));
  }
}

TEST_CASE("the largest norm of a curve: attained, and a proven bound above it", "[bernstein]") {
  Rng rng(8);
  for (int trial = 0; trial < 10; ++trial) {
    const Points p = random_points(rng, 7, 3);
    double dense = 0.0;
    for (int i = 0; i <= 100000; ++i) dense = std::max(dense, evaluate(p, i / 100000.0).norm());
    const NormMaximum m = max_norm(p);
    CHECK(m.upper >= dense - 1e-12);
    CHECK(m.upper >= m.value);
    CHECK(m.value == Approx(dense).margin(1e-7));
  }
}

TEST_CASE("the minimum at any magnitude ends, with a bound that holds", "[bernstein]") {
  // An absolute tolerance cannot be met at 1e300 (the spacing of doubles there is 1e284):
  // the tolerance scales with the coefficients.
  Rng rng(8);
  for (double scale : {1e-300, 1.0, 1e150, 1e300}) {
    const Coefficients c = scale * random_points(rng, 12, 1).col(0);
    const Minimum m = minimum(c);
    double dense = INFINITY;
    for (int i = 0; i <= 20000; ++i) dense = std::min(dense, evaluate(c, i / 20000.0));
    CHECK(m.lower <= dense + 1e-12 * std::abs(dense));
    CHECK(m.value - m.lower <= 1e-9 * std::max(1.0, c.cwiseAbs().maxCoeff()));
  }
  // A zero tolerance asks for the impossible: the piece limit ends it, and the lower bound
  // is still proven.
  const Coefficients wavy = random_points(rng, 30, 1).col(0);
  const Minimum m = minimum(wavy, 0.0);
  double dense = INFINITY;
  for (int i = 0; i <= 20000; ++i) dense = std::min(dense, evaluate(wavy, i / 20000.0));
  CHECK(m.lower <= dense + 1e-12);
  CHECK(m.value == Approx(dense).margin(1e-6));
}

TEST_CASE("LGL quadrature with M nodes is exact to degree 2M - 3, and no further", "[bernstein]") {
  for (int m : {2, 3, 5, 10, 20, 40}) {
    const Quadrature q = legendre_gauss_lobatto(m);
    CHECK(q.nodes(0) == -1.0);
    CHECK(q.nodes(m - 1) == 1.0);
    CHECK(q.weights.sum() == Approx(2.0).epsilon(1e-13));
    for (int i = 1; i < m; ++i) CHECK(q.nodes(i) > q.nodes(i - 1));
    auto error = [&](int degree) {
      double sum = 0.0;
      for (int i = 0; i < m; ++i) sum += q.weights(i) * std::pow(q.nodes(i), degree);
      const double exact = degree % 2 ? 0.0 : 2.0 / (degree + 1);
      return std::abs(sum - exact);
    };
    for (int degree = 0; degree <= 2 * m - 3; ++degree) CHECK(error(degree) < 1e-12);
    // The bound is tight: q(x) = (1 - x^2) prod_interior (x - x_i)^2 has degree 2M - 2 and
    // vanishes at every node, so the rule gives 0 for its positive integral (computed exactly
    // by the 2M-node rule).
    auto q_of = [&](double x) {
      double v = 1.0 - x * x;
      for (int i = 1; i + 1 < m; ++i) v *= (x - q.nodes(i)) * (x - q.nodes(i));
      return v;
    };
    const Quadrature fine = legendre_gauss_lobatto(2 * m);
    double exact = 0.0, rule = 0.0;
    for (int i = 0; i < 2 * m; ++i) exact += fine.weights(i) * q_of(fine.nodes(i));
    for (int i = 0; i < m; ++i) rule += q.weights(i) * q_of(q.nodes(i));
    CHECK(exact > 0.0);
    CHECK(std::abs(rule) < 1e-12 * exact);
  }
}

TEST_CASE("the value matrix maps control points to values at the nodes", "[bernstein]") {
  Rng rng(8);
  const Points p = random_points(rng, 10, 2);
  const Quadrature q = legendre_gauss_lobatto(15);
  const Eigen::VectorXd t = (q.nodes.array() + 1.0) / 2.0;
  const Points values = value_matrix(10, t) * p;
  for (Eigen::Index i = 0; i < t.size(); ++i)
    CHECK((values.row(i) - evaluate(p, t(i))).norm() < 1e-10);
  // The time integral of a polynomial by LGL equals its Bernstein integral.
  const Coefficients c = p.col(0);
  CHECK(0.5 * q.weights.dot(value_matrix(10, t) * c) == Approx(integral(c)).epsilon(1e-12));
}

TEST_CASE("evaluation by the basis agrees with de Casteljau to rounding", "[bernstein]") {
  Rng rng(7);
  for (int n : {1, 2, 5, 10, 24, 40, 60}) {
    const Points p = random_points(rng, n, 3);
    for (double t : {0.0, 1e-9, 0.013, 0.25, 0.5, 0.71, 0.999, 1.0}) {
      const Eigen::VectorXd by_basis = evaluate_by_basis(p, t);
      const Eigen::VectorXd casteljau = evaluate(p, t).transpose();
      INFO("n = " << n << ", t = " << t);
      CHECK((by_basis - casteljau).cwiseAbs().maxCoeff() <= 64 * 2.2e-16 * p.cwiseAbs().maxCoeff());
    }
    CHECK(evaluate_by_basis(p, 0.0).transpose() == p.row(0));
    CHECK(evaluate_by_basis(p, 1.0).transpose() == p.row(n));
  }
}
