#include "signal/local_polynomial.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace saferoute::signal {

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
  const double h = options.half_window_s;
  const int terms = options.degree + 1;
  ValueAndRate out{std::vector<double>(queries.size()), std::vector<double>(queries.size())};
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const double q = queries[k];
    const auto lo = std::lower_bound(t.begin(), t.end(), q - h);
    const auto hi = std::upper_bound(t.begin(), t.end(), q + h);
    const auto n = static_cast<Eigen::Index>(hi - lo);
    if (n < terms + 1) {
      throw std::invalid_argument("local_polynomial_fit: only " + std::to_string(n) +
                                  " samples within the window at t = " + std::to_string(q) +
                                  " s (need " + std::to_string(terms + 1) + ")");
    }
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
