#include "signal/local_polynomial.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace saferoute::signal {
namespace {

// The half-width to use at q: the requested one, or, in a gap, the distance to the
// farthest of the `needed` samples nearest to q.
double window_half_width(std::span<const double> t, double q, double half_window,
                         std::size_t needed) {
  const auto in_window = std::upper_bound(t.begin(), t.end(), q + half_window) -
                         std::lower_bound(t.begin(), t.end(), q - half_window);
  if (static_cast<std::size_t>(in_window) >= needed) return half_window;
  // Merge outwards from q, taking the nearer neighbour each time.
  std::size_t right = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), q) - t.begin());
  std::size_t left = right;  // samples [left, right) taken
  double reach = 0.0;
  for (std::size_t taken = 0; taken < needed; ++taken) {
    const bool take_left = right == t.size() || (left > 0 && q - t[left - 1] <= t[right] - q);
    reach = take_left ? q - t[--left] : t[right++] - q;
  }
  return std::max(half_window, reach * (1.0 + 1e-12));
}

}  // namespace

ValueAndRate local_polynomial_fit(std::span<const double> t, std::span<const double> x,
                                  std::span<const double> queries,
                                  const LocalPolynomialOptions& options) {
  if (t.size() != x.size()) throw std::invalid_argument("local_polynomial_fit: size mismatch");
  if (options.degree < 1 || options.degree > 4 || !(options.half_window_s > 0.0)) {
    throw std::invalid_argument("local_polynomial_fit: degree must be 1..4, window positive");
  }
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) throw std::invalid_argument("local_polynomial_fit: t not increasing");
  }
  const int terms = options.degree + 1;
  const auto needed = static_cast<std::size_t>(terms + 1);
  if (t.size() < needed) {
    throw std::invalid_argument("local_polynomial_fit: " + std::to_string(t.size()) +
                                " samples, need at least " + std::to_string(needed));
  }
  ValueAndRate out{std::vector<double>(queries.size()), std::vector<double>(queries.size())};
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const double q = queries[k];
    const double h = window_half_width(t, q, options.half_window_s, needed);
    const auto lo = std::lower_bound(t.begin(), t.end(), q - h);
    const auto hi = std::upper_bound(t.begin(), t.end(), q + h);
    const auto n = static_cast<Eigen::Index>(hi - lo);
    // Vandermonde in the scaled time u = (t - q) / h in [-1, 1], which keeps it well
    // conditioned whatever the rate; solved by Householder QR.
    Eigen::MatrixXd vander(n, terms);
    Eigen::VectorXd rhs(n);
    const std::size_t first = static_cast<std::size_t>(lo - t.begin());
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = (t[first + static_cast<std::size_t>(i)] - q) / h;
      double power = 1.0;
      for (int j = 0; j < terms; ++j, power *= u) vander(i, j) = power;
      rhs(i) = x[first + static_cast<std::size_t>(i)];
    }
    const Eigen::VectorXd coeff = vander.colPivHouseholderQr().solve(rhs);
    out.value[k] = coeff(0);
    out.rate[k] = coeff(1) / h;
  }
  return out;
}

}  // namespace saferoute::signal
