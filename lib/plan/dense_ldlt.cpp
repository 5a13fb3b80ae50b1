#include "plan/dense_ldlt.hpp"

#include <cmath>
#include <utility>

namespace saferoute::plan {
namespace {

const double kAlpha = (1.0 + std::sqrt(17.0)) / 8.0;

// Swaps rows and columns i < j (both >= k) of the symmetric trailing block stored in the
// lower triangle, with rows i and j of the factor's columns before k.
void symmetric_swap(Eigen::MatrixXd& a, Eigen::Index i, Eigen::Index j) {
  if (i == j) return;
  const Eigen::Index n = a.rows();
  a.row(i).head(i).swap(a.row(j).head(i));  // the factor's rows and the block left of i
  for (Eigen::Index t = i + 1; t < j; ++t) std::swap(a(t, i), a(j, t));  // between i and j
  a.col(i).tail(n - j - 1).swap(a.col(j).tail(n - j - 1));               // below j
  std::swap(a(i, i), a(j, j));
}

// The entry (r, c) of the symmetric trailing block stored in the lower triangle.
double entry(const Eigen::MatrixXd& a, Eigen::Index r, Eigen::Index c) {
  return r >= c ? a(r, c) : a(c, r);
}

}  // namespace

void DenseLdlt::factor(Eigen::MatrixXd a) {
  const Eigen::Index n = a.rows();
  swap_.clear();
  blocks_.clear();
  first_.clear();
  for (Eigen::Index k = 0; k < n;) {
    const Eigen::Index below = n - k - 1;
    const double diagonal = std::abs(a(k, k));
    Eigen::Index imax = 0;
    const double column = below > 0 ? a.col(k).tail(below).cwiseAbs().maxCoeff(&imax) : 0.0;
    imax += k + 1;
    Eigen::Index step = 1, pivot_row = k;
    if (std::max(diagonal, column) == 0.0) {
      // A zero column: a zero 1x1 block, nothing to eliminate.
    } else if (diagonal >= kAlpha * column) {
      // 1x1 pivot at k.
    } else {
      // The largest entry of row imax of the trailing block, off its diagonal.
      double row = 0.0;
      for (Eigen::Index j = k; j < n; ++j)
        if (j != imax) row = std::max(row, std::abs(entry(a, imax, j)));
      if (diagonal * row >= kAlpha * column * column) {
        // 1x1 pivot at k.
      } else if (std::abs(a(imax, imax)) >= kAlpha * row) {
        pivot_row = imax;  // 1x1 pivot at imax
      } else {
        step = 2;
        pivot_row = imax;  // 2x2 pivot on k and imax
      }
    }
    symmetric_swap(a, k + step - 1, pivot_row);
    swap_.push_back(static_cast<int>(pivot_row));
    first_.push_back(static_cast<int>(k));
    const Eigen::Index rest = n - k - step;
    if (step == 1) {
      const double d = a(k, k);
      blocks_.push_back({d, 0.0, 0.0, false});
      if (d != 0.0 && rest > 0) {
        const Eigen::VectorXd w = a.col(k).tail(rest);
        a.bottomRightCorner(rest, rest).selfadjointView<Eigen::Lower>().rankUpdate(w, -1.0 / d);
        a.col(k).tail(rest) = w / d;
      }
    } else {
      const double p = a(k, k), q = a(k + 1, k), r = a(k + 1, k + 1);
      blocks_.push_back({p, q, r, true});
      if (rest > 0) {
        // trailing -= W D^-1 W' with D^-1 = [r -q; -q p] / det: three symmetric updates.
        const double det = p * r - q * q;
        const Eigen::VectorXd w1 = a.col(k).tail(rest), w2 = a.col(k + 1).tail(rest);
        auto trailing = a.bottomRightCorner(rest, rest).selfadjointView<Eigen::Lower>();
        trailing.rankUpdate(w1, -r / det);
        trailing.rankUpdate(w1, w2, q / det);
        trailing.rankUpdate(w2, -p / det);
        a.col(k).tail(rest) = (r * w1 - q * w2) / det;
        a.col(k + 1).tail(rest) = (p * w2 - q * w1) / det;
      }
    }
    k += step;
  }
  factor_ = std::move(a);
}

void DenseLdlt::solve(Eigen::Ref<Eigen::VectorXd> b) const {
  const Eigen::Index n = factor_.rows();
  // The factor's rows were swapped with the matrix's (as in LU with partial pivoting):
  // P b first, then L's columns.
  for (std::size_t s = 0; s < blocks_.size(); ++s)
    std::swap(b(first_[s] + (blocks_[s].two_by_two ? 1 : 0)), b(swap_[s]));
  for (std::size_t s = 0; s < blocks_.size(); ++s) {
    const Eigen::Index k = first_[s], step = blocks_[s].two_by_two ? 2 : 1, rest = n - k - step;
    if (rest > 0)
      b.tail(rest).noalias() -= factor_.block(k + step, k, rest, step) * b.segment(k, step);
  }
  // D's blocks.
  for (std::size_t s = 0; s < blocks_.size(); ++s) {
    const Block& d = blocks_[s];
    const Eigen::Index k = first_[s];
    if (!d.two_by_two) {
      b(k) /= d.a;
      continue;
    }
    const double det = d.a * d.c - d.b * d.b, x = b(k), y = b(k + 1);
    b(k) = (d.c * x - d.b * y) / det;
    b(k + 1) = (d.a * y - d.b * x) / det;
  }
  // Backward: L' in reverse, then P' b.
  for (std::size_t s = blocks_.size(); s-- > 0;) {
    const Eigen::Index k = first_[s], step = blocks_[s].two_by_two ? 2 : 1, rest = n - k - step;
    if (rest > 0)
      b.segment(k, step).noalias() -=
          factor_.block(k + step, k, rest, step).transpose() * b.tail(rest);
  }
  for (std::size_t s = blocks_.size(); s-- > 0;)
    std::swap(b(first_[s] + (blocks_[s].two_by_two ? 1 : 0)), b(swap_[s]));
}

}  // namespace saferoute::plan
