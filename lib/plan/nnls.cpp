#include "plan/nnls.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace saferoute::plan {

namespace {

// The least-squares solution on the passive columns (the others zero).
Eigen::VectorXd passive_solution(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                                 const std::vector<char>& passive) {
  std::vector<Eigen::Index> columns;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    if (passive[static_cast<std::size_t>(j)]) columns.push_back(j);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(a.cols());
  if (columns.empty()) return z;
  const Eigen::MatrixXd sub = a(Eigen::all, columns);
  const Eigen::VectorXd solved = sub.colPivHouseholderQr().solve(b);
  for (std::size_t k = 0; k < columns.size(); ++k)
    z(columns[k]) = solved(static_cast<Eigen::Index>(k));
  return z;
}

}  // namespace

NonnegativeLeastSquares nonnegative_least_squares(const Eigen::MatrixXd& a,
                                                  const Eigen::VectorXd& b, int max_iterations) {
  const Eigen::Index n = a.cols();
  if (max_iterations <= 0) max_iterations = 3 * static_cast<int>(std::max<Eigen::Index>(n, 1));
  // The tolerance of the optimality test, in the gradient's units: rounding of A' r.
  const double tolerance = 10.0 * Eigen::NumTraits<double>::epsilon() *
                           static_cast<double>(std::max<Eigen::Index>(n, 1)) *
                           std::max(1.0, a.cwiseAbs().maxCoeff() * b.cwiseAbs().maxCoeff());
  NonnegativeLeastSquares r;
  r.y = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(static_cast<std::size_t>(n), 0);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const Eigen::VectorXd w = a.transpose() * (b - a * r.y);
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w(j) > tolerance && (best < 0 || w(j) > w(best)))
        best = j;
    if (best < 0) {
      r.converged = true;
      break;
    }
    passive[static_cast<std::size_t>(best)] = 1;
    // Inner loop: step towards the passive least-squares solution until it is positive,
    // dropping the columns that reach zero on the way.
    for (Eigen::Index inner = 0; inner <= n; ++inner) {
      const Eigen::VectorXd z = passive_solution(a, b, passive);
      double step = 1.0;
      bool positive = true;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!passive[static_cast<std::size_t>(j)] || z(j) > 0.0) continue;
        positive = false;
        step = std::min(step, r.y(j) / (r.y(j) - z(j)));
      }
      if (positive) {
        r.y = z;
        break;
      }
      r.y += step * (z - r.y);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && r.y(j) <= 0.0) {
          passive[static_cast<std::size_t>(j)] = 0;
          r.y(j) = 0.0;
        }
    }
  }
  r.residual = (a * r.y - b).norm();
  return r;
}

}  // namespace saferoute::plan
