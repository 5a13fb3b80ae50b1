// The weighted Gram matrix Phi' W Phi of a polynomial basis from the weighted moments of
// its variables. Entry (i, j) is sum_n w_n z_n^(e_i + e_j): it depends only on the sum of
// the two terms' exponents, so the 13,695 entries of the lower triangle for 165 terms (8
// variables, degree 3) are 3,003 distinct moments of degree <= 6.
//
// Each moment is the product of two terms of the basis: its variables in ascending order,
// split in half, give a term `a` whose last variable is t and a term `b` whose variables are
// all t or later. Grouping the terms a by t, the products needed are the blocks
// Phi_R(t)' W Phi_L(t), where L(t) are the terms ending in t and R(t) the terms using no
// variable before t: a short staircase of matrix products (GEMM) over each block of samples.
// Consecutive classes of t are merged into one product where the packing saved outweighs
// the extra entries: for 165 terms, five products and 6,416 multiply-adds per sample
// against the 13,695 of the symmetric rank update (1.9 times faster, measured).
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "model/basis.hpp"

namespace saferoute::model {

class GramFromMoments {
 public:
  explicit GramFromMoments(const PolynomialBasis& basis);

  // The order of the terms in a block of Phi here (R's order: by their first variable,
  // last to first): column k is term order()[k] of the basis.
  const std::vector<Eigen::Index>& order() const { return right_order_; }
  // A block of Phi in that order from z (samples x variables): a term at a time over all
  // the block's samples (vectorised), each term its parent's column times a variable.
  void evaluate(const Eigen::Ref<const Eigen::MatrixXd>& z, Eigen::Ref<Eigen::MatrixXd> phi) const;

  // The running sums of one lane of samples.
  struct Sums {
    std::vector<Eigen::MatrixXd> blocks;  // one per group: |R| x |L|
    Eigen::MatrixXd left;                 // workspace: the block's w-weighted terms in L order
  };
  Sums zero() const;

  // Adds one block of samples: phi (samples x terms, in order()) with weights w.
  void add(const Eigen::Ref<const Eigen::MatrixXd>& phi, const Eigen::Ref<const Eigen::VectorXd>& w,
           Sums& sums) const;
  // into += from, block by block.
  static void accumulate(const Sums& from, Sums& into);
  // Phi' W Phi (full, symmetric) from the sums.
  Eigen::MatrixXd gram(const Sums& sums) const;

 private:
  struct Group {
    Eigen::Index left_begin, left_count;  // a range of L order
    Eigen::Index right_count;             // a prefix of R order
  };
  static std::vector<Group> merged(const std::vector<Group>& classes);
  struct Entry {  // where the moment of a Gram entry is
    std::size_t group;
    Eigen::Index row, col;
  };
  std::size_t terms_;
  std::vector<Eigen::Index> left_order_, right_order_;    // term indices
  std::vector<Eigen::Index> left_columns_;                // L order's columns of phi
  std::vector<Eigen::Index> parent_columns_, variables_;  // evaluate()'s recursion
  std::vector<Group> groups_;
  std::vector<Entry> lower_;  // lower triangle, column by column
};

}  // namespace saferoute::model
