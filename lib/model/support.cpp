#include "model/support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "random/random.hpp"

namespace saferoute::model {
namespace {

constexpr std::size_t kSubsample = 5000;
constexpr double kMinRadius = 0.05;  // z units: a support of coinciding samples still has room

Eigen::VectorXd restricted(const Support& s, const double* z) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(s.features.size()));
  for (std::size_t i = 0; i < s.features.size(); ++i)
    v(static_cast<Eigen::Index>(i)) = z[s.features[i]];
  return v;
}

}  // namespace

// A loop with no temporaries, leaving a point once its partial sum is past the nearest so
// far: path-plan's verification asks for every sample of the flight and every person (4,001
// times each), and the matrix expression's allocations were a quarter of a short run.
double Support::nearest(const double* z) const {
  const Eigen::VectorXd v = restricted(*this, z);
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    double d = 0.0;
    for (Eigen::Index j = 0; j < points.cols() && d < best; ++j) {
      const double e = points(i, j) - v(j);
      d += e * e;
    }
    best = std::min(best, d);
  }
  return std::sqrt(best);
}

Support fit_support(const Eigen::MatrixXd& z, const std::vector<bool>& used, std::size_t count,
                    std::uint64_t seed) {
  Support s;
  for (std::size_t f = 0; f < used.size(); ++f)
    if (used[f]) s.features.push_back(f);
  if (s.features.empty() || z.rows() == 0 || count == 0) return s;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(z.rows()));
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  rng.shuffle(order.begin(), order.end());
  order.resize(std::min(order.size(), kSubsample));
  Eigen::MatrixXd sample(static_cast<Eigen::Index>(order.size()),
                         static_cast<Eigen::Index>(s.features.size()));
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = 0; j < s.features.size(); ++j)
      sample(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          z(order[i], static_cast<Eigen::Index>(s.features[j]));
  // Farthest-point sampling: each new point the sample farthest from those chosen.
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(sample.rows(), INFINITY);
  std::vector<Eigen::Index> chosen;
  Eigen::Index next = 0;
  while (chosen.size() < std::min<std::size_t>(count, static_cast<std::size_t>(sample.rows()))) {
    chosen.push_back(next);
    nearest = nearest.cwiseMin((sample.rowwise() - sample.row(next)).rowwise().squaredNorm());
    nearest.maxCoeff(&next);
  }
  s.points.resize(static_cast<Eigen::Index>(chosen.size()), sample.cols());
  for (std::size_t i = 0; i < chosen.size(); ++i)
    s.points.row(static_cast<Eigen::Index>(i)) = sample.row(chosen[i]);
  s.radius = std::max(kMinRadius, std::sqrt(nearest.maxCoeff()));
  return s;
}

}  // namespace saferoute::model
