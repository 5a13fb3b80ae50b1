#include "model/basis.hpp"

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

}  // namespace saferoute::model
