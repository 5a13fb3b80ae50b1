// The dense symmetric indefinite factorisation P A P' = L D L' of Bunch and Kaufman
// (partial pivoting: 1x1 and 2x2 blocks in D, growth bounded by the pivot choice with
// alpha = (1 + sqrt 17) / 8), for the dense core of the planner's KKT systems
// (plan/kkt.hpp). Written on Eigen's vectorised symmetric rank updates of the lower
// triangle: Debian's reference LAPACK (dsytrf, on the reference BLAS) made up 40% of a
// solve.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace saferoute::plan {

class DenseLdlt {
 public:
  // Factors the symmetric matrix given by its lower triangle (the upper is not read). A
  // column whose remaining entries are all zero gives a zero 1x1 block: the matrix is
  // singular.
  void factor(Eigen::MatrixXd a);
  // A x = b in place (after factor, with no zero block).
  void solve(Eigen::Ref<Eigen::VectorXd> b) const;

  // The blocks of D: a 1x1 block [a] or a 2x2 block [a b; b c], for the inertia.
  struct Block {
    double a, b, c;
    bool two_by_two;
  };
  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  Eigen::MatrixXd factor_;  // L below the diagonal, D's blocks on and next to it
  std::vector<int> swap_;   // per step: the row swapped with the block's last row
  std::vector<Block> blocks_;
  std::vector<int> first_;  // per block: its first row
};

}  // namespace saferoute::plan
