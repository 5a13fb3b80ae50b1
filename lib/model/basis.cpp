#include "model/basis.hpp"

#include <cmath>
#include <stdexcept>

namespace saferoute::model {

PolynomialBasis::PolynomialBasis(std::size_t variables, int degree, const std::vector<bool>& used)
    : variables_(variables), degree_(degree) {
  if (variables == 0 || degree < 0 || degree > 8 || (!used.empty() && used.size() != variables)) {
    throw std::invalid_argument("polynomial basis: need >= 1 variable and degree 0..8");
  }
  exponents_.push_back(std::vector<int>(variables, 0));
  parent_.push_back(0);
  variable_.push_back(0);
  // Terms of degree d are those of degree d - 1 times a variable at or after their last
  // variable: every multiset of variables exactly once.
  std::vector<std::size_t> last_variable{0};
  std::size_t previous_begin = 0, previous_end = 1;
  for (int d = 1; d <= degree; ++d) {
    for (std::size_t p = previous_begin; p < previous_end; ++p) {
      for (std::size_t v = (d == 1 ? 0 : last_variable[p]); v < variables; ++v) {
        if (!used.empty() && !used[v]) continue;
        std::vector<int> e = exponents_[p];
        ++e[v];
        exponents_.push_back(std::move(e));
        parent_.push_back(p);
        variable_.push_back(v);
        last_variable.push_back(v);
      }
    }
    previous_begin = previous_end;
    previous_end = exponents_.size();
  }
}

std::map<std::vector<int>, std::size_t> term_index(const PolynomialBasis& basis) {
  std::map<std::vector<int>, std::size_t> index;
  for (std::size_t j = 0; j < basis.size(); ++j) index.emplace(basis.exponents()[j], j);
  return index;
}

Clipped soft_clip(double u, double low, double high, double width) {
  if (!(width > 0.0) || (u >= low && u <= high)) return {u, 1.0, 0.0};
  const double side = u > high ? 1.0 : -1.0;  // beyond high, or below low
  const double edge = u > high ? high : low;
  const double t = std::tanh(side * (u - edge) / width);
  const double slope = 1.0 - t * t;
  return {edge + side * width * t, slope, -2.0 * side * t * slope / width};
}

Clipped Standardisation::z_of(std::size_t i, double x) const {
  if (held[i]) return {0.0, 0.0, 0.0};
  const double scale = 1.0 / sd[i], u = (x - mean[i]) * scale;
  if (!bounded) return {u, scale, 0.0};
  const double low = (min[i] - mean[i]) * scale, high = (max[i] - mean[i]) * scale;
  const Clipped c = soft_clip(u, low, high, margin * (high - low));
  return {c.value, c.first * scale, c.second * scale * scale};
}

}  // namespace saferoute::model
