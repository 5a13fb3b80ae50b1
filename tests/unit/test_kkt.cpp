#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "plan/dense_ldlt.hpp"
#include "plan/kkt.hpp"
#include "plan/nnls.hpp"
#include "random/random.hpp"

using namespace saferoute;
using saferoute::plan::kkt::Factorisation;

namespace {

// A symmetric matrix as the triplets Ipopt gives (lower triangle) and as a dense matrix.
struct Triplets {
  int n = 0;
  std::vector<int> rows, columns;
  std::vector<double> values;
  void add(int r, int c, double v) {
    rows.push_back(std::max(r, c));
    columns.push_back(std::min(r, c));
    values.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < values.size(); ++k) {
      a(rows[k], columns[k]) += values[k];
      if (rows[k] != columns[k]) a(columns[k], rows[k]) += values[k];
    }
    return a;
  }
};

// Ipopt's augmented system: n variables (dense Hessian), e equality rows, i inequality
// rows with slacks; slack_scale sets D_s (small near convergence), delta_c the
// regularisation of the constraint block (0: none).
Triplets augmented(int n, int e, int i, double slack_scale, double delta_c, std::uint64_t seed) {
  Rng rng(seed);
  Triplets t;
  t.n = n + i + e + i;
  const int slack = n, equality = n + i, inequality = n + i + e;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c <= r; ++c) t.add(r, c, rng.normal() + (r == c ? 0.5 : 0.0));
  for (int k = 0; k < i; ++k) t.add(slack + k, slack + k, slack_scale * rng.uniform(0.1, 10.0));
  for (int k = 0; k < e; ++k) {
    t.add(equality + k, equality + k, -delta_c);
    for (int c = 0; c < n; ++c)
      if (rng.uniform() < 0.5) t.add(equality + k, c, rng.normal());
  }
  for (int k = 0; k < i; ++k) {
    t.add(inequality + k, inequality + k, -delta_c);
    t.add(inequality + k, slack + k, -1.0);
    for (int c = 0; c < n; ++c) t.add(inequality + k, c, rng.normal());
  }
  return t;
}

int negative_eigenvalues(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues();
  return static_cast<int>((ev.array() < 0.0).count());
}

// Factors and solves with a random right-hand side; checks the inertia and the residual.
void check(const Triplets& t, double tolerance) {
  Factorisation f(t.n, t.rows, t.columns);
  REQUIRE(f.factorise(t.values.data(), 1e-8) == Factorisation::Status::ok);
  const Eigen::MatrixXd a = t.dense();
  CHECK(f.negative_eigenvalues() == negative_eigenvalues(a));
  Rng rng(99);
  Eigen::VectorXd b(t.n), x(t.n);
  for (int k = 0; k < t.n; ++k) b(k) = rng.normal();
  x = b;
  f.solve(x.data());
  const Eigen::VectorXd exact = a.fullPivLu().solve(b);
  CHECK((x - exact).norm() <= tolerance * exact.norm());
}

}  // namespace

TEST_CASE("kkt: an augmented system is solved exactly, with its inertia") {
  for (std::uint64_t seed : {1, 2, 3}) {
    check(augmented(12, 2, 30, 1.0, 0.0, seed), 1e-10);
    check(augmented(12, 2, 30, 1.0, 1e-8, seed), 1e-10);
  }
}

TEST_CASE("kkt: the variables and the equality multipliers form the core") {
  const Triplets t = augmented(10, 3, 40, 1.0, 0.0, 5);
  Factorisation f(t.n, t.rows, t.columns);
  REQUIRE(f.factorise(t.values.data(), 1e-8) == Factorisation::Status::ok);
  CHECK(f.core_size() == 13);
}

// Variables x (n, the last is t_f) and e (one per excess row), the excess rows
// f(x) - e <= b with slacks: e is adjacent to its row's multiplier and to t_f only, and
// those two are adjacent, so e is a chain node of degree 2. `excess_diagonal` scales e's
// diagonal (2 gamma t_f w_j / T).
Triplets excess_system(int n, int rows, double excess_diagonal) {
  Rng rng(13);
  Triplets t;
  t.n = n + rows + rows + rows;  // x, e, slacks, multipliers
  const int excess = n, slack = n + rows, multiplier = n + 2 * rows;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c <= r; ++c) t.add(r, c, rng.normal() + (r == c ? 2.0 : 0.0));
  for (int k = 0; k < rows; ++k) {
    t.add(excess + k, excess + k, excess_diagonal * rng.uniform(0.5, 2.0));
    t.add(excess + k, n - 1, rng.normal());
    t.add(slack + k, slack + k, rng.uniform(0.1, 10.0));
    t.add(multiplier + k, multiplier + k, 0.0);
    t.add(multiplier + k, slack + k, -1.0);
    t.add(multiplier + k, excess + k, -1.0);
    for (int c = 0; c < n; ++c) t.add(multiplier + k, c, rng.normal());
  }
  return t;
}

TEST_CASE("kkt: the penalty's excess variables are eliminated without fill") {
  const int n = 9;
  const Triplets t = excess_system(n, 20, 1.0);
  check(t, 1e-10);
  Factorisation f(t.n, t.rows, t.columns);
  REQUIRE(f.factorise(t.values.data(), 1e-8) == Factorisation::Status::ok);
  CHECK(f.core_size() == n);
}

TEST_CASE("kkt: chain pivots that fail together go to the core together") {
  // Excess diagonals of 1e-12 against couplings of order 1: every one of the 30 chain
  // pivots fails the threshold test in the same factorisation. All of them move to the
  // core in one round: two plans in all (the first, and the one with them in the core),
  // where stopping at each failure made 31.
  const Triplets t = excess_system(9, 30, 1e-12);
  check(t, 1e-8);
  Factorisation f(t.n, t.rows, t.columns);
  REQUIRE(f.factorise(t.values.data(), 1e-8) == Factorisation::Status::ok);
  CHECK(f.plans_made() <= 2);
  CHECK(f.core_size() > 9);
}

TEST_CASE("kkt: tiny and huge slack diagonals (near convergence) stay accurate") {
  // D_s of 1e-12 to 1e-11 (an inactive row): two 1x1 pivots would divide by it; the 2x2
  // pivot does not. D_s of 1e4 to 1e5 (an active row) leaves a condition number near 1e10.
  check(augmented(8, 1, 25, 1e-12, 0.0, 7), 1e-9);
  check(augmented(8, 1, 25, 1e4, 0.0, 8), 1e-6);
}

TEST_CASE("kkt: any symmetric pattern, duplicates and both triangles") {
  Rng rng(11);
  Triplets t;
  t.n = 40;
  for (int r = 0; r < t.n; ++r) {
    t.add(r, r, rng.normal());
    for (int c = 0; c < r; ++c)
      if (rng.uniform() < 0.1) {
        const double v = rng.normal();
        t.rows.push_back(c);  // the upper triangle, in two halves
        t.columns.push_back(r);
        t.values.push_back(0.5 * v);
        t.add(r, c, 0.5 * v);
      }
  }
  check(t, 1e-8);
}

TEST_CASE("kkt: a zero pivot moves its node to the core; a singular matrix is reported") {
  Triplets t;
  t.n = 3;  // [0 1 0; 1 0 1; 0 1 2]: node 0 has a zero diagonal
  t.add(0, 0, 0.0);
  t.add(1, 0, 1.0);
  t.add(1, 1, 0.0);
  t.add(2, 1, 1.0);
  t.add(2, 2, 2.0);
  check(t, 1e-12);

  Triplets s;
  s.n = 2;  // [1 1; 1 1]
  s.add(0, 0, 1.0);
  s.add(1, 0, 1.0);
  s.add(1, 1, 1.0);
  Factorisation f(s.n, s.rows, s.columns);
  CHECK(f.factorise(s.values.data(), 1e-8) == Factorisation::Status::singular);
  CHECK(f.rank() == 1);
}

TEST_CASE("kkt: an index outside the matrix is refused") {
  CHECK_THROWS_AS(Factorisation(2, {0, 2}, {0, 0}), std::invalid_argument);
}

TEST_CASE("dense LDL': Bunch-Kaufman pivoting solves indefinite matrices with their inertia") {
  Rng rng(21);
  for (int n : {1, 2, 3, 7, 40, 120}) {
    Eigen::MatrixXd a(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) a(r, c) = a(c, r) = rng.normal();
    // A zero diagonal block, as the equality multipliers give: 2x2 pivots are needed.
    a.bottomRightCorner(n / 3, n / 3).setZero();
    plan::DenseLdlt f;
    f.factor(a);
    int negative = 0;
    for (const auto& b : f.blocks()) {
      if (!b.two_by_two) {
        negative += b.a < 0.0;
      } else {
        const double det = b.a * b.c - b.b * b.b;
        negative += det < 0.0 ? 1 : (b.a + b.c < 0.0 ? 2 : 0);
      }
    }
    CHECK(negative == negative_eigenvalues(a));
    Eigen::VectorXd b(n);
    for (int k = 0; k < n; ++k) b(k) = rng.normal();
    Eigen::VectorXd x = b;
    f.solve(x);
    CHECK((a * x - b).norm() <= 1e-10 * (a.norm() * x.norm() + b.norm()));
  }
}

TEST_CASE("non-negative least squares: its optimality conditions, and the best of all supports",
          "[nnls]") {
  using saferoute::plan::nonnegative_least_squares;
  // A = I: the projection of b onto the non-negative orthant.
  Eigen::VectorXd b(3), projected(3);
  b << 1.5, -2.0, 0.25;
  projected << 1.5, 0.0, 0.25;
  CHECK((nonnegative_least_squares(Eigen::MatrixXd::Identity(3, 3), b).y - projected).norm() <
        1e-14);
  Rng rng(31);
  for (int trial = 0; trial < 40; ++trial) {
    const int m = 4 + trial % 5, n = 2 + trial % 5;  // under- and overdetermined
    Eigen::MatrixXd a(m, n);
    Eigen::VectorXd rhs(m);
    for (int i = 0; i < m; ++i) {
      rhs(i) = rng.normal();
      for (int j = 0; j < n; ++j) a(i, j) = rng.normal();
    }
    const auto fit = nonnegative_least_squares(a, rhs);
    REQUIRE(fit.converged);
    // Karush-Kuhn-Tucker: y >= 0, the gradient A'(b - A y) <= 0 where y = 0, = 0 where y > 0.
    const Eigen::VectorXd w = a.transpose() * (rhs - a * fit.y);
    for (int j = 0; j < n; ++j) {
      CHECK(fit.y(j) >= 0.0);
      CHECK(w(j) <= 1e-12);
      if (fit.y(j) > 0.0) CHECK(std::abs(w(j)) <= 1e-12);
    }
    // No support does better: the least-squares solution of every subset of the columns
    // that is non-negative has at least the residual found.
    double best = rhs.norm();
    for (int mask = 1; mask < (1 << n); ++mask) {
      std::vector<Eigen::Index> columns;
      for (int j = 0; j < n; ++j)
        if (mask & (1 << j)) columns.push_back(j);
      const Eigen::MatrixXd sub = a(Eigen::all, columns);
      const Eigen::VectorXd z = sub.colPivHouseholderQr().solve(rhs);
      if (z.minCoeff() >= 0.0) best = std::min(best, (sub * z - rhs).norm());
    }
    CHECK(fit.residual <= best + 1e-12);
    CHECK(std::abs(fit.residual - (a * fit.y - rhs).norm()) <= 1e-14);
  }
}
