// Non-negative least squares by Lawson and Hanson's active-set method: min |A y - b| over
// y >= 0. The solver uses it to find the multipliers that show a point is stationary
// (plan/refinement.hpp): a few hundred columns at most, solved densely.
#pragma once

#include <Eigen/Dense>

namespace saferoute::plan {

struct NonnegativeLeastSquares {
  Eigen::VectorXd y;
  double residual = 0.0;   // |A y - b| (2-norm)
  bool converged = false;  // the optimality conditions hold (else the iteration cap ended it)
};

// Columns of A that are zero get y = 0. The iteration cap (0: three times the columns) only
// guards against cycling, which rounding can cause.
NonnegativeLeastSquares nonnegative_least_squares(const Eigen::MatrixXd& a,
                                                  const Eigen::VectorXd& b, int max_iterations = 0);

}  // namespace saferoute::plan
