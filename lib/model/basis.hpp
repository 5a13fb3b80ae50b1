// phi(x): every monomial of total degree <= p in the standardised features, in graded
// order (the constant, then degree 1, 2, ...; within a degree, lexicographic). Each
// monomial is its parent (one degree lower) times one variable, so a whole basis vector
// costs one multiplication per term.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <vector>

#include "features/features.hpp"

namespace saferoute::model {

class PolynomialBasis {
 public:
  // `used` (empty: all): the variables that may appear; the others are in no term.
  PolynomialBasis(std::size_t variables, int degree, const std::vector<bool>& used = {});

  std::size_t size() const { return parent_.size(); }
  std::size_t variables() const { return variables_; }
  int degree() const { return degree_; }
  // exponents()[j][i]: the power of variable i in term j.
  const std::vector<std::vector<int>>& exponents() const { return exponents_; }

  // phi[0..size()) from z[0..variables()). Scalar may be an autodiff type.
  template <typename Scalar>
  void evaluate(const Scalar* z, Scalar* phi) const {
    phi[0] = Scalar(1.0);
    for (std::size_t j = 1; j < parent_.size(); ++j) phi[j] = phi[parent_[j]] * z[variable_[j]];
  }
  // Term j is term parent(j) times variable variable(j) (term 0, the constant, has none).
  std::size_t parent(std::size_t j) const { return parent_[j]; }
  std::size_t variable(std::size_t j) const { return variable_[j]; }

 private:
  std::size_t variables_;
  int degree_;
  std::vector<std::vector<int>> exponents_;
  std::vector<std::size_t> parent_;  // term j = term parent_[j] * z[variable_[j]]
  std::vector<std::size_t> variable_;
};

// The index of each term of `basis` by its exponent vector.
std::map<std::vector<int>, std::size_t> term_index(const PolynomialBasis& basis);

// A value and its first two derivatives.
struct Clipped {
  double value, first, second;
};

// u inside [low, high] as it is; outside, pulled smoothly into the range widened by `width`
// on each side: low - w tanh((low - u) / w) below, high + w tanh((u - high) / w) above,
// which meet the identity with the same first and second derivatives (C2). With its
// derivatives with respect to u.
Clipped soft_clip(double u, double low, double high, double width);

// The features' training mean and standard deviation: z = (x - mean) / sd; a feature
// `held` (its training spread below a physical floor: it carries no information there) is
// held at its mean, z = 0, and is in no term of the basis. With `bounded`, z outside the
// training range [min, max] is pulled into that range widened by `margin` (a fraction of
// it) on each side by soft_clip (C2, as the planner's Hessian needs): a polynomial of z
// then takes outside the data no value it does not take on that widened box.
struct Standardisation {
  std::array<double, features::kFeatureCount> mean{};
  std::array<double, features::kFeatureCount> sd{};
  std::array<bool, features::kFeatureCount> held{};
  bool bounded = false;
  std::array<double, features::kFeatureCount> min{}, max{};  // training range, raw units
  double margin = 0.1;

  // z of feature i at raw value x, with dz/dx and d2z/dx2.
  Clipped z_of(std::size_t i, double x) const;
  std::array<double, features::kFeatureCount> apply(const double* x) const {
    std::array<double, features::kFeatureCount> z;
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = z_of(i, x[i]).value;
    return z;
  }
  // The features that may appear in the basis.
  std::vector<bool> used() const {
    std::vector<bool> u(held.size());
    for (std::size_t i = 0; i < held.size(); ++i) u[i] = !held[i];
    return u;
  }
};

}  // namespace saferoute::model
