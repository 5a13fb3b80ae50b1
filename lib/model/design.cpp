#include "model/design.hpp"

#include <cmath>

#include "model/parallel.hpp"
#include "signal/statistics.hpp"

namespace saferoute::model {
namespace {
constexpr std::size_t kBlock = 1024;  // samples per block of Phi
constexpr std::size_t kLanes = 8;     // fixed partition: results do not depend on threads
}  // namespace

Standardisation standardisation_of(const Dataset& data,
                                   const std::array<double, features::kFeatureCount>& min_spread) {
  Standardisation s;
  for (std::size_t f = 0; f < features::kFeatureCount; ++f) {
    const auto row = data.x.row(static_cast<Eigen::Index>(f));
    const std::vector<double> values(row.begin(), row.end());
    const signal::MeanSd spread = signal::mean_and_sd(values);
    s.mean[f] = spread.mean;
    s.min[f] = row.minCoeff();
    s.max[f] = row.maxCoeff();
    s.sd[f] = spread.sd > 0.0 ? spread.sd : 1.0;
    s.held[f] = !(spread.sd >= min_spread[f]);
  }
  return s;
}

Design::Design(const Dataset& data, const PolynomialBasis& basis,
               const Standardisation& standardisation, int threads)
    : data_(data), basis_(basis), z_(features::kFeatureCount, data.x.cols()), threads_(threads) {
  for (Eigen::Index n = 0; n < data.x.cols(); ++n) {
    const auto z = standardisation.apply(data.x.col(n).data());
    for (std::size_t f = 0; f < z.size(); ++f) z_(static_cast<Eigen::Index>(f), n) = z[f];
  }
}

Eigen::VectorXd Design::predict(const Eigen::VectorXd& beta) const {
  const std::size_t n = data_.size();
  Eigen::VectorXd f(static_cast<Eigen::Index>(n));
  run_lanes(kLanes, threads_, [&](std::size_t lane) {
    Eigen::VectorXd phi(static_cast<Eigen::Index>(basis_.size()));
    for (std::size_t i = lane * n / kLanes; i < (lane + 1) * n / kLanes; ++i) {
      basis_.evaluate(z_.col(static_cast<Eigen::Index>(i)).data(), phi.data());
      f(static_cast<Eigen::Index>(i)) = beta.dot(phi);
    }
  });
  return f;
}

void Design::normal_equations(const Eigen::VectorXd& w, Eigen::MatrixXd& g,
                              Eigen::VectorXd& b) const {
  const auto m = static_cast<Eigen::Index>(basis_.size());
  const std::size_t n = data_.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<Eigen::MatrixXd> gram(kLanes, Eigen::MatrixXd::Zero(m, m));
  std::vector<Eigen::VectorXd> rhs(kLanes, Eigen::VectorXd::Zero(m));
  run_lanes(kLanes, threads_, [&](std::size_t lane) {
    Eigen::MatrixXd phi(m, static_cast<Eigen::Index>(kBlock));
    Eigen::VectorXd wy(static_cast<Eigen::Index>(kBlock));
    for (std::size_t blk = lane; blk < blocks; blk += kLanes) {
      const std::size_t first = blk * kBlock, count = std::min(kBlock, n - first);
      for (std::size_t j = 0; j < count; ++j) {
        const auto i = static_cast<Eigen::Index>(first + j);
        const auto col = static_cast<Eigen::Index>(j);
        basis_.evaluate(z_.col(i).data(), phi.col(col).data());
        phi.col(col) *= std::sqrt(w(i));
        wy(col) = std::sqrt(w(i)) * data_.y(i);
      }
      const auto cols = static_cast<Eigen::Index>(count);
      gram[lane].selfadjointView<Eigen::Lower>().rankUpdate(phi.leftCols(cols));
      rhs[lane].noalias() += phi.leftCols(cols) * wy.head(cols);
    }
  });
  g = Eigen::MatrixXd::Zero(m, m);
  b = Eigen::VectorXd::Zero(m);
  for (std::size_t l = 0; l < kLanes; ++l) {
    g += gram[l];
    b += rhs[l];
  }
  g = g.selfadjointView<Eigen::Lower>();
}

Eigen::VectorXd Design::weighted_least_squares(const Eigen::VectorXd& w, double ridge,
                                               LeastSquaresReport* report) const {
  Eigen::MatrixXd g;
  Eigen::VectorXd b;
  normal_equations(w, g, b);
  const auto m = g.rows();
  for (Eigen::Index j = 1; j < m; ++j) g(j, j) += ridge;
  // Equilibrate, then a thresholded eigen-solve (a pseudo-inverse).
  Eigen::VectorXd d(m);
  for (Eigen::Index j = 0; j < m; ++j) d(j) = g(j, j) > 0.0 ? 1.0 / std::sqrt(g(j, j)) : 1.0;
  const Eigen::MatrixXd scaled = d.asDiagonal() * g * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double cut = 1e-12 * lambda.maxCoeff();
  Eigen::VectorXd inverse(m);
  std::size_t dropped = 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    if (lambda(j) > cut) {
      inverse(j) = 1.0 / lambda(j);
    } else {
      inverse(j) = 0.0;
      ++dropped;
    }
  }
  if (report) report->dropped_directions = dropped;
  const Eigen::MatrixXd& v = eig.eigenvectors();
  const Eigen::VectorXd u = v * inverse.asDiagonal() * (v.transpose() * (d.asDiagonal() * b));
  return d.asDiagonal() * u;
}

}  // namespace saferoute::model
