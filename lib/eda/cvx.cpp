#include "eda/cvx.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "eda/filters.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "signal/resample.hpp"
#include "signal/statistics.hpp"

namespace saferoute::eda {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A lower-banded operator with three diagonals, acting on rows 2 .. n-1 only (cvxEDA's A
// and M have zero first rows: the first two samples carry the initial state).
struct Band3 {
  std::array<double, 3> c;  // coefficients of x[i], x[i-1], x[i-2]
  VectorXd apply(const VectorXd& x) const {
    VectorXd y = VectorXd::Zero(x.size());
    for (Eigen::Index i = 2; i < x.size(); ++i)
      y[i] = c[0] * x[i] + c[1] * x[i - 1] + c[2] * x[i - 2];
    return y;
  }
  VectorXd apply_transpose(const VectorXd& v) const {
    // y[i] = c0 v[i] + c1 v[i+1] + c2 v[i+2] over the rows that exist (i + k >= 2): one
    // independent sum per output, so the loop vectorises.
    const Eigen::Index n = v.size();
    VectorXd y = VectorXd::Zero(n);
    const auto term = [&](Eigen::Index i, int k) {
      return i + k < n && i + k >= 2 ? c[k] * v[i + k] : 0.0;
    };
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(2, n); ++i)
      y[i] = term(i, 0) + term(i, 1) + term(i, 2);
    for (Eigen::Index i = 2; i + 2 < n; ++i) y[i] = c[0] * v[i] + c[1] * v[i + 1] + c[2] * v[i + 2];
    for (Eigen::Index i = std::max<Eigen::Index>(2, n - 2); i < n; ++i)
      y[i] = term(i, 0) + term(i, 1) + term(i, 2);
    return y;
  }
  // Adds this' diag(w) this to a symmetric pentadiagonal matrix (main, first and second
  // subdiagonals indexed by their row).
  void add_gram(const VectorXd& w, VectorXd& d0, VectorXd& d1, VectorXd& d2) const {
    // Gathered per output entry (row l of the operator adds w[l] c_a c_b to entry
    // (l - a, l - b)), so the loop vectorises; rows 0 and 1 carry no weight.
    const Eigen::Index n = w.size();
    const auto add = [&](Eigen::Index i, const auto& weight) {
      d0[i] += c[0] * c[0] * weight(i) + c[1] * c[1] * weight(i + 1) + c[2] * c[2] * weight(i + 2);
      d1[i] += c[0] * c[1] * weight(i) + c[1] * c[2] * weight(i + 1);
      d2[i] += c[0] * c[2] * weight(i);
    };
    const auto checked = [&](Eigen::Index l) { return l >= 2 && l < n ? w[l] : 0.0; };
    const auto plain = [&](Eigen::Index l) { return w[l]; };
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(2, n); ++i) add(i, checked);
    for (Eigen::Index i = 2; i + 2 < n; ++i) add(i, plain);
    for (Eigen::Index i = std::max<Eigen::Index>(2, n - 2); i < n; ++i) add(i, checked);
  }
};

// sum_k a[k] b[k] for k < n, in four running sums (the long dot products of the
// factorisation are otherwise bound by the latency of one chain of additions).
inline double dot(const double* a, const double* b, Eigen::Index n) {
  if (n <= 2) return n <= 0 ? 0.0 : n == 1 ? a[0] * b[0] : a[0] * b[0] + a[1] * b[1];
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}

// A symmetric matrix stored by the rows of its lower envelope (row i from column first[i]
// to the diagonal), factored in place as L D L'. Fill-in stays inside the envelope, so with
// an ordering that keeps every row short the factorisation costs O(sum of row widths).
class EnvelopeLdl {
 public:
  explicit EnvelopeLdl(std::vector<Eigen::Index> first)
      : first_(std::move(first)), base_(first_.size()), inverse_pivot_(first_.size()) {
    std::size_t offset = 0;
    for (std::size_t i = 0; i < first_.size(); ++i) {
      // Entry (i, j) is at base_[i] + j (the offsets stay non-negative: first[i] <= i).
      base_[i] = static_cast<std::ptrdiff_t>(offset) - first_[i];
      if (static_cast<Eigen::Index>(i) - first_[i] > kLongRow)
        long_rows_.push_back(static_cast<Eigen::Index>(i));
      offset += static_cast<std::size_t>(static_cast<Eigen::Index>(i) - first_[i] + 1);
    }
    values_.assign(offset, 0.0);
  }
  Eigen::Index size() const { return static_cast<Eigen::Index>(first_.size()); }
  // Entry (i, j) of the lower triangle, first[i] <= j <= i.
  double& at(Eigen::Index i, Eigen::Index j) { return row(i)[j]; }
  std::vector<double>& values() { return values_; }

  // False when a pivot is not positive: the matrix is positive definite in exact arithmetic,
  // so that means rounding has taken over.
  bool factor() {
    done_ = first_;
    std::size_t next_long = 0;  // the first long row after i
    // The inverse pivots of rows i - 1 and i - 2, in registers for the band's rows.
    double inverse_last = 0.0, inverse_before = 0.0;
    for (Eigen::Index i = 0; i < size(); ++i) {
      const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
      if (i - fi == 2) {
        // A row of the band (columns i - 2 and i - 1): the general steps below, written out.
        double* r = row(i);
        const double u2 = r[i - 2];
        const double u1 = first_[static_cast<std::size_t>(i - 1)] <= i - 2
                              ? r[i - 1] - u2 * row(i - 1)[i - 2]
                              : r[i - 1];
        r[i - 2] = u2 * inverse_before;
        r[i - 1] = u1 * inverse_last;
        const double diagonal = (r[i] - u2 * r[i - 2]) - u1 * r[i - 1];
        if (!(diagonal > 0.0)) return false;
        r[i] = diagonal;
        inverse_before = inverse_last;
        inverse_last = inverse_pivot_[static_cast<std::size_t>(i)] = 1.0 / diagonal;
        continue;
      }
      if (i - fi <= kLongRow) {
        advance_short(i);
      } else {
        // A long row, and with it the later long rows that reach back before column i:
        // their entries up to column i - 1 need only rows that are final, and the chains of
        // several rows side by side hide each other's latency.
        while (next_long < long_rows_.size() && long_rows_[next_long] <= i) ++next_long;
        std::array<Eigen::Index, kAlongside + 1> rows{i};
        int count = 1;
        for (std::size_t l = next_long; l < long_rows_.size() && count <= kAlongside; ++l) {
          if (first_[static_cast<std::size_t>(long_rows_[l])] < i) rows[count++] = long_rows_[l];
        }
        advance(rows.data(), count, i);
      }
      double* r = row(i);
      double diagonal = r[i];
      for (Eigen::Index j = fi; j < i; ++j) {
        const double u = r[j];
        r[j] = u * inverse_pivot_[static_cast<std::size_t>(j)];
        diagonal -= u * r[j];
      }
      if (!(diagonal > 0.0)) return false;
      r[i] = diagonal;
      inverse_before = inverse_last;
      inverse_last = inverse_pivot_[static_cast<std::size_t>(i)] = 1.0 / diagonal;
    }
    return true;
  }
  void solve(VectorXd& x) const {
    // The last two results are kept in registers: most rows are the band's two entries, and
    // reading back what was just stored would add the store's latency to every step.
    double last = 0.0, before_last = 0.0;
    for (Eigen::Index i = 0; i < size(); ++i) {
      const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
      const double* r = row(i);
      const double xi = i - fi == 2 ? (x[i] - r[i - 2] * before_last) - r[i - 1] * last
                                    : x[i] - dot(r + fi, x.data() + fi, i - fi);
      x[i] = xi;
      before_last = last;
      last = xi;
    }
    for (Eigen::Index i = 0; i < size(); ++i) x[i] *= inverse_pivot_[static_cast<std::size_t>(i)];
    for (Eigen::Index i = size() - 1; i >= 0; --i) {
      const double* r = row(i);
      const double xi = x[i];
      const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
      if (i - fi == 2) {
        x[i - 2] -= r[i - 2] * xi;
        x[i - 1] -= r[i - 1] * xi;
      } else {
        for (Eigen::Index k = fi; k < i; ++k) x[k] -= r[k] * xi;
      }
    }
  }

 private:
  // Rows longer than this are worked alongside each other, up to kAlongside at a time.
  static constexpr Eigen::Index kLongRow = 16;
  static constexpr int kAlongside = 5;

  // The first pass of the given rows (ascending) from where each stopped to column until - 1:
  // entry j becomes H_ij - sum_k<j L_jk (L_ik D_k), the row holding L_ik D_k meanwhile.
  void advance(const Eigen::Index* rows, int count, Eigen::Index until) {
    std::array<double*, kAlongside + 1> r;
    std::array<Eigen::Index, kAlongside + 1> first, start;
    Eigen::Index from = until;
    for (int g = 0; g < count; ++g) {
      const auto at = static_cast<std::size_t>(rows[g]);
      r[g] = row(rows[g]);
      first[g] = first_[at];
      start[g] = done_[at];
      from = std::min(from, start[g]);
      done_[at] = until;
    }
    for (Eigen::Index j = from; j < until; ++j) {
      const double* other = row(j);
      const Eigen::Index fj = first_[static_cast<std::size_t>(j)];
      for (int g = 0; g < count; ++g) {
        if (j < start[g]) continue;
        const Eigen::Index k0 = std::max(first[g], fj);
        double* ri = r[g];
        if (j - k0 == 2) {
          // The band's recurrence (most entries): r[j - 1], just made, enters last, so a
          // step waits for one multiplication and one subtraction.
          ri[j] = (ri[j] - ri[j - 2] * other[j - 2]) - ri[j - 1] * other[j - 1];
        } else {
          ri[j] -= dot(ri + k0, other + k0, j - k0);
        }
      }
    }
  }

  void advance_short(Eigen::Index i) {
    double* r = row(i);
    const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
    for (Eigen::Index j = fi; j < i; ++j) {
      const Eigen::Index k0 = std::max(fi, first_[static_cast<std::size_t>(j)]);
      r[j] -= dot(r + k0, row(j) + k0, j - k0);
    }
  }

  double* row(Eigen::Index i) { return values_.data() + base_[static_cast<std::size_t>(i)]; }
  const double* row(Eigen::Index i) const {
    return values_.data() + base_[static_cast<std::size_t>(i)];
  }
  std::vector<Eigen::Index> first_, done_, long_rows_;
  std::vector<std::ptrdiff_t> base_;
  std::vector<double> inverse_pivot_;
  std::vector<double> values_;
};

// The tonic regressors R = [C B]: a constant, a linear ramp (i + 1) / n, and cubic B-splines
// (a box of one knot spacing convolved with itself four times, peak 1) centred on every
// knot k * spacing inside the recording.
struct TonicBasis {
  Eigen::Index n = 0, spacing = 0;
  std::vector<double> spline;  // the B-spline's samples, centred on index half
  Eigen::Index half = 0, knots = 0;
  VectorXd ramp_;  // column 1: (i + 1) / n

  TonicBasis(Eigen::Index samples, Eigen::Index knot_spacing) : n(samples), spacing(knot_spacing) {
    std::vector<double> s(1, 1.0);
    for (int pass = 0; pass < 4; ++pass) {  // convolve with a box of `spacing` ones
      std::vector<double> next(s.size() + static_cast<std::size_t>(spacing) - 1, 0.0);
      double running = 0.0;
      for (std::size_t i = 0; i < next.size(); ++i) {
        if (i < s.size()) running += s[i];
        if (i >= static_cast<std::size_t>(spacing))
          running -= s[i - static_cast<std::size_t>(spacing)];
        next[i] = running;
      }
      s = std::move(next);
    }
    // Four boxes make a support of 4 spacing - 3 samples, symmetric about its middle.
    const double peak = *std::max_element(s.begin(), s.end());
    for (double& v : s) v /= peak;
    spline = std::move(s);
    half = static_cast<Eigen::Index>(spline.size() / 2);
    knots = (n + spacing - 1) / spacing;
    ramp_ = VectorXd::LinSpaced(n, 1.0, static_cast<double>(n)) / static_cast<double>(n);
  }
  Eigen::Index size() const { return 2 + knots; }
  // Rows [lo, hi) where column j is non-zero.
  std::pair<Eigen::Index, Eigen::Index> support(Eigen::Index j) const {
    if (j < 2) return {0, n};
    const Eigen::Index centre = (j - 2) * spacing;
    return {std::max<Eigen::Index>(0, centre - half),
            std::min<Eigen::Index>(n, centre - half + static_cast<Eigen::Index>(spline.size()))};
  }
  double at(Eigen::Index i, Eigen::Index j) const {
    if (j == 0) return 1.0;
    if (j == 1) return static_cast<double>(i + 1) / static_cast<double>(n);
    return spline[static_cast<std::size_t>(i - (j - 2) * spacing + half)];
  }
  // Column j >= 2 on its rows support(j): the B-spline's samples there.
  Eigen::Map<const VectorXd> spline_rows(Eigen::Index j) const {
    const auto [lo, hi] = support(j);
    return {spline.data() + (lo - (j - 2) * spacing + half), hi - lo};
  }
  VectorXd apply(const VectorXd& coef) const {
    VectorXd y = coef[0] + coef[1] * ramp().array();
    for (Eigen::Index j = 2; j < size(); ++j) {
      const auto [lo, hi] = support(j);
      y.segment(lo, hi - lo) += coef[j] * spline_rows(j);
    }
    return y;
  }
  VectorXd apply_transpose(const VectorXd& v) const {
    VectorXd y(size());
    y[0] = v.sum();
    y[1] = ramp().dot(v);
    for (Eigen::Index j = 2; j < size(); ++j) {
      const auto [lo, hi] = support(j);
      y[j] = spline_rows(j).dot(v.segment(lo, hi - lo));
    }
    return y;
  }
  const VectorXd& ramp() const { return ramp_; }
  MatrixXd gram() const {  // R'R
    MatrixXd g = MatrixXd::Zero(size(), size());
    for (Eigen::Index j = 0; j < size(); ++j) {
      for (Eigen::Index k = 0; k <= j; ++k) {
        const auto [lo_j, hi_j] = support(j);
        const auto [lo_k, hi_k] = support(k);
        double acc = 0.0;
        for (Eigen::Index i = std::max(lo_j, lo_k); i < std::min(hi_j, hi_k); ++i)
          acc += at(i, j) * at(i, k);
        g(j, k) = g(k, j) = acc;
      }
    }
    return g;
  }
};

// The QP in the variables q (n) and c = [d; l], with the driver constraint A q = s >= 0 on
// rows 2 .. n-1, and the Newton systems of its interior-point iterations.
class Qp {
 public:
  Qp(const VectorXd& y, double delta, const CvxOptions& o)
      : y_(y),
        n_(y.size()),
        basis_(y.size(), std::max<Eigen::Index>(1, std::lround(o.knot_spacing_s / delta))),
        gamma_(o.gamma) {
    const double a1 = 1.0 / std::min(o.tau2_s, o.tau1_s), a0 = 1.0 / std::max(o.tau2_s, o.tau1_s);
    const double scale = (a1 - a0) * delta * delta;
    a_.c = {(a1 * delta + 2.0) * (a0 * delta + 2.0) / scale,
            (2.0 * a1 * a0 * delta * delta - 8.0) / scale,
            (a1 * delta - 2.0) * (a0 * delta - 2.0) / scale};
    m_.c = {1.0, 2.0, 1.0};
    gram_ = basis_.gram();
    for (Eigen::Index j = 2; j < basis_.size(); ++j) gram_(j, j) += gamma_;
    // Linear terms: alpha 1'A q - y'M q - y'R c.
    fq_ =
        o.alpha * a_.apply_transpose(constraint_rows(VectorXd::Ones(n_))) - m_.apply_transpose(y_);
    fc_ = -basis_.apply_transpose(y_);
    my_ = m_.apply_transpose(y_);
    order_unknowns();
    assemble_constant_part();
  }

  Eigen::Index nc() const { return basis_.size(); }
  // |[f_q; f_c]|: the linear term, by which cvxopt makes the dual residual relative.
  double linear_norm() const { return std::sqrt(fq_.squaredNorm() + fc_.squaredNorm()); }
  const Band3& a() const { return a_; }
  const Band3& m() const { return m_; }
  const TonicBasis& basis() const { return basis_; }

  // Zero on the rows without a constraint.
  VectorXd constraint_rows(VectorXd v) const {
    v.head(std::min<Eigen::Index>(2, n_)).setZero();
    return v;
  }
  // The objective, 0.5 |M q + R c - y|^2 + alpha 1'A q + 0.5 gamma |l|^2, and its gradient
  // H x + f, from one evaluation of the fit M q + R c.
  double gradient(const VectorXd& q, const VectorXd& c, VectorXd& gq, VectorXd& gc) const {
    const VectorXd fit = m_.apply(q) + basis_.apply(c);
    gq = m_.apply_transpose(fit) + fq_;
    gc = basis_.apply_transpose(fit) + fc_;
    const auto spline = c.tail(basis_.size() - 2);
    gc.tail(basis_.size() - 2) += gamma_ * spline;
    return 0.5 * (fit - y_).squaredNorm() + (fq_ + my_).dot(q) +
           0.5 * gamma_ * spline.squaredNorm();
  }

  // Factors H + A' diag(w) A for the constraint weights w = z / s, its diagonal raised by
  // the fraction `shift` of itself (a regularised Newton matrix, when rounding has made the
  // exact one indefinite).
  bool factor(const VectorXd& w, double shift = 0.0) {
    ldl_->values() = constant_part_;
    VectorXd d0 = VectorXd::Zero(n_), d1 = VectorXd::Zero(n_), d2 = VectorXd::Zero(n_);
    a_.add_gram(w, d0, d1, d2);
    add_bands(d0, d1, d2);
    if (shift > 0.0) {
      for (Eigen::Index i = 0; i < ldl_->size(); ++i) ldl_->at(i, i) *= 1.0 + shift;
    }
    return ldl_->factor();
  }
  // Solves (H + A' W A) [dq; dc] = [bq; bc] with the last factorisation.
  void solve(const VectorXd& bq, const VectorXd& bc, VectorXd& dq, VectorXd& dc) const {
    VectorXd x(ldl_->size());
    for (Eigen::Index i = 0; i < n_; ++i) x[position_q_[i]] = bq[i];
    for (Eigen::Index j = 0; j < nc(); ++j) x[position_c_[j]] = bc[j];
    ldl_->solve(x);
    dq.resize(n_);
    dc.resize(nc());
    for (Eigen::Index i = 0; i < n_; ++i) dq[i] = x[position_q_[i]];
    for (Eigen::Index j = 0; j < nc(); ++j) dc[j] = x[position_c_[j]];
  }

 private:
  // The Newton matrix's unknowns in time order, each spline coefficient right after the
  // last q it couples with, the constant and the slope last: every row of the envelope is
  // then short (3 for q, about four knot spacings for a spline coefficient) except the last
  // two, so the envelope LDL' is linear in n.
  void order_unknowns() {
    position_q_.resize(static_cast<std::size_t>(n_));
    position_c_.resize(static_cast<std::size_t>(nc()));
    Eigen::Index next = 0, j = 2;
    for (Eigen::Index i = 0; i < n_; ++i) {
      position_q_[i] = next++;
      while (j < nc() && basis_.support(j).second - 1 <= i) position_c_[j++] = next++;
    }
    position_c_[0] = next++;
    position_c_[1] = next++;
    std::vector<Eigen::Index> first(static_cast<std::size_t>(next));
    std::iota(first.begin(), first.end(), Eigen::Index{0});
    const auto couple = [&](Eigen::Index a, Eigen::Index b) {
      auto& f = first[static_cast<std::size_t>(std::max(a, b))];
      f = std::min(f, std::min(a, b));
    };
    for (Eigen::Index i = 1; i < n_; ++i)
      couple(position_q_[i], position_q_[std::max<Eigen::Index>(0, i - 2)]);
    for (Eigen::Index k = 0; k < nc(); ++k) {
      couple(position_c_[k], position_q_[coupled_rows(k).first]);
      for (Eigen::Index l = 0; l < k; ++l) {
        if (gram_(k, l) != 0.0) couple(position_c_[k], position_c_[l]);
      }
    }
    ldl_.emplace(std::move(first));
  }
  // Rows [lo, hi) of q coupled with column k of R through M'R.
  std::pair<Eigen::Index, Eigen::Index> coupled_rows(Eigen::Index k) const {
    const auto [lo, hi] = basis_.support(k);
    return {std::max<Eigen::Index>(0, lo - 2), hi};
  }
  void add(Eigen::Index a, Eigen::Index b, double v) {
    ldl_->at(std::max(a, b), std::min(a, b)) += v;
  }
  void add_bands(const VectorXd& d0, const VectorXd& d1, const VectorXd& d2) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      add(position_q_[i], position_q_[i], d0[i]);
      if (i >= 1) add(position_q_[i], position_q_[i - 1], d1[i]);
      if (i >= 2) add(position_q_[i], position_q_[i - 2], d2[i]);
    }
  }
  // M'M, M'R and R'R + gamma: the part of the Newton matrix that does not change.
  void assemble_constant_part() {
    VectorXd d0 = VectorXd::Zero(n_), d1 = VectorXd::Zero(n_), d2 = VectorXd::Zero(n_);
    m_.add_gram(VectorXd::Ones(n_), d0, d1, d2);
    add_bands(d0, d1, d2);
    for (Eigen::Index k = 0; k < nc(); ++k) {
      const auto [lo, hi] = basis_.support(k);
      // Captured by value: clang before 16 cannot capture a structured binding by reference.
      const auto r = [&, lo = lo, hi = hi](Eigen::Index i) {
        return i >= lo && i < hi && i >= 2 ? basis_.at(i, k) : 0.0;
      };
      const auto [row_lo, row_hi] = coupled_rows(k);
      for (Eigen::Index i = row_lo; i < row_hi; ++i) {
        const double v = m_.c[0] * r(i) + (i + 1 < n_ ? m_.c[1] * r(i + 1) : 0.0) +
                         (i + 2 < n_ ? m_.c[2] * r(i + 2) : 0.0);
        if (v != 0.0) add(position_c_[k], position_q_[i], v);
      }
      for (Eigen::Index l = 0; l <= k; ++l) {
        if (gram_(k, l) != 0.0) add(position_c_[k], position_c_[l], gram_(k, l));
      }
    }
    constant_part_ = ldl_->values();
  }

  VectorXd y_;
  Eigen::Index n_;
  TonicBasis basis_;
  double gamma_;
  Band3 a_, m_;
  MatrixXd gram_;
  VectorXd fq_, fc_, my_;  // my_ = M'y
  std::vector<Eigen::Index> position_q_, position_c_;
  std::optional<EnvelopeLdl> ldl_;
  std::vector<double> constant_part_;
};

// Primal and dual residuals accepted at the end, relative, and the duality gap accepted
// whatever the relative gap (cvxopt's default feastol and abstol).
constexpr double kFeasibility = 1e-7;
constexpr double kAbsoluteGap = 1e-7;

// The regularisation of a Newton matrix that rounding has made indefinite: the first and
// the largest relative raise of its diagonal.
constexpr double kFirstShift = 1e-15, kLastShift = 1e-4;

// The largest step in (0, 1] that keeps s + step ds >= 0 and z + step dz >= 0 (the
// constraint rows' segments).
template <typename V>
double step_to_boundary(const V& s, const V& ds, const V& z, const V& dz) {
  const double inf = std::numeric_limits<double>::infinity();
  const double to_s = (ds.array() < 0.0).select(-s.array() / ds.array(), inf).minCoeff();
  const double to_z = (dz.array() < 0.0).select(-z.array() / dz.array(), inf).minCoeff();
  return std::min({1.0, to_s, to_z});
}

}  // namespace

CvxSolution cvx_solve(const std::vector<double>& y_in, double rate_hz, const CvxOptions& o) {
  if (!(o.tau2_s > 0.0 && o.tau1_s > 0.0 && o.tau2_s != o.tau1_s))
    io::fail_usage("cvx: the two time constants must be positive and different");
  const Eigen::Index n = static_cast<Eigen::Index>(y_in.size());
  if (n < 3) io::fail_data("cvx needs at least 3 samples");
  const VectorXd y = Eigen::Map<const VectorXd>(y_in.data(), n);
  Qp qp(y, 1.0 / rate_hz, o);
  const double rows = static_cast<double>(n - 2);
  VectorXd q = VectorXd::Zero(n), c = VectorXd::Zero(qp.nc());
  VectorXd s = qp.constraint_rows(VectorXd::Ones(n)), z = s;
  CvxSolution out;
  const double scale = 1.0 + y.lpNorm<Eigen::Infinity>();
  const double constant = 0.5 * y.squaredNorm();
  // The constraint rows 2 .. n-1 of the vectors that live on them.
  const auto rows_of = [&](VectorXd& v) { return v.tail(n - 2); };
  VectorXd rp = VectorXd::Zero(n), w = VectorXd::Zero(n), rc = VectorXd::Zero(n),
           t = VectorXd::Zero(n), ds = VectorXd::Zero(n), dz = VectorXd::Zero(n);
  VectorXd gq, gc, dq, dc;
  bool regularised = false;  // a Newton matrix has needed its diagonal raised
  for (out.iterations = 0; out.iterations < o.max_iterations; ++out.iterations) {
    const double objective = qp.gradient(q, c, gq, gc);
    const VectorXd a_z = qp.a().apply_transpose(z);
    const VectorXd rd = gq - a_z;                            // dual residual (q)
    rows_of(rp) = qp.a().apply(q).tail(n - 2) - rows_of(s);  // primal residual
    out.gap = s.dot(z);
    const double mu = out.gap / rows;
    // Stop on a small duality gap with both residuals small against the size of the terms
    // they balance (the dual residual cancels A'z, whose terms reach 1e4 and more).
    const double dual_scale = 1.0 + a_z.lpNorm<Eigen::Infinity>() + gq.lpNorm<Eigen::Infinity>();
    const bool feasible = rd.lpNorm<Eigen::Infinity>() <= kFeasibility * dual_scale &&
                          gc.lpNorm<Eigen::Infinity>() <= kFeasibility * scale &&
                          rp.lpNorm<Eigen::Infinity>() <= kFeasibility * scale;
    if (feasible && (out.gap <= kAbsoluteGap || out.gap <= o.tolerance * std::abs(objective))) {
      out.converged = true;
      break;
    }
    // cvxopt's own tests (coneqp, as cvxEDA runs it): residuals in 2-norm, the dual one
    // relative to the linear term's norm, both within its feastol; the gap within its
    // abstol, or relative to its objective, which lacks the constant 0.5 y'y, within
    // reltol. The tests above are stricter: on a 1228 s recording at 1000 Hz the dual
    // residual stalled at 8.2e-6 against their 7.1e-6, which is cvxopt's 3e-9 against 1e-7.
    const auto cvxopt_accepts = [&] {
      const double dual =
          std::sqrt(rd.squaredNorm() + gc.squaredNorm()) / std::max(1.0, qp.linear_norm());
      return dual <= kFeasibility && rp.norm() <= kFeasibility &&
             (out.gap <= kAbsoluteGap || out.gap <= o.tolerance * std::abs(objective - constant));
    };
    if (regularised && cvxopt_accepts()) {
      out.converged = true;
      break;
    }
    rows_of(w) = rows_of(z).cwiseQuotient(rows_of(s));
    if (!qp.factor(w)) {
      // Rounding has taken over the Newton matrix (near the optimum the weights span twenty
      // and more orders of magnitude, and a pivot comes out non-positive): the point is
      // accepted if it meets cvxopt's tests; else the step is taken with the matrix's
      // diagonal raised by the least relative amount that lets it factor (1e-15, 1e-14,
      // ... up to 1e-4: the raise perturbs the step, and with a first raise of 1e-12 the
      // dual residual grew a thousandfold), and from then on cvxopt's tests stop the QP too
      // (the stricter ones stall at the residuals' rounding). The real recordings joined
      // end to end (B then A, B twice) stopped by rounding at iterations 23 and 25 without
      // the raise, short of either test; with it they converge at 25 and 27.
      if (cvxopt_accepts()) {
        out.converged = true;
        break;
      }
      bool factored = false;
      for (double shift = kFirstShift; !factored && shift <= kLastShift; shift *= 10.0)
        factored = qp.factor(w, shift);
      if (!factored) {
        out.rounding_stopped = true;
        break;
      }
      regularised = true;
    }
    // One Newton direction for the complementarity target rc (= the wanted s o z change):
    // dq, dc from the reduced system, then ds = A dq + rp and dz = (rc - z o ds) / s.
    const auto direction = [&] {
      rows_of(t) = (rows_of(rc) - rows_of(z).cwiseProduct(rows_of(rp))).cwiseQuotient(rows_of(s));
      qp.solve(qp.a().apply_transpose(t) - rd, -gc, dq, dc);
      rows_of(ds) = qp.a().apply(dq).tail(n - 2) + rows_of(rp);
      rows_of(dz) = (rows_of(rc) - rows_of(z).cwiseProduct(rows_of(ds))).cwiseQuotient(rows_of(s));
      return step_to_boundary(rows_of(s), rows_of(ds), rows_of(z), rows_of(dz));
    };
    rows_of(rc) = -rows_of(s).cwiseProduct(rows_of(z));
    const double affine = direction();
    const double mu_affine =
        (rows_of(s) + affine * rows_of(ds)).dot(rows_of(z) + affine * rows_of(dz)) / rows;
    const double sigma = std::pow(mu_affine / mu, 3);
    rows_of(rc) =
        (-rows_of(s).cwiseProduct(rows_of(z)) - rows_of(ds).cwiseProduct(rows_of(dz))).array() +
        sigma * mu;
    const double step = 0.99 * direction();
    if (!std::isfinite(step) || !dq.allFinite() || !dc.allFinite()) break;  // not converged
    q += step * dq;
    c += step * dc;
    rows_of(s) += step * rows_of(ds);
    rows_of(z) += step * rows_of(dz);
  }
  const VectorXd phasic = qp.m().apply(q), driver = qp.a().apply(q), tonic = qp.basis().apply(c);
  out.phasic.assign(phasic.data(), phasic.data() + n);
  out.driver.assign(driver.data(), driver.data() + n);
  out.tonic.assign(tonic.data(), tonic.data() + n);
  out.drift = {c[0], c[1]};
  out.spline.assign(c.data() + 2, c.data() + c.size());
  out.objective = qp.gradient(q, c, gq, gc);
  return out;
}

Decomposition cvx(const std::vector<double>& sc, double rate_hz, const CvxOptions& o) {
  io::check_range(io::range::eda_rate, rate_hz, "sampling rate");
  const double n = static_cast<double>(sc.size());
  if (n / rate_hz < cvx_minimum_s(o)) {
    io::fail_data("the recording is too short for cvx: at least two knot spacings (" +
                  io::format_general(cvx_minimum_s(o), 4) + " s) are needed");
  }
  const auto [mean, sd] = signal::mean_and_sd(sc);
  if (!(sd > 0.0)) io::fail_data("the conductance is a flat line: nothing to decompose");
  std::vector<double> z(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) z[i] = (sc[i] - mean) / sd;
  const double rate = std::min(rate_hz, o.max_rate_hz);
  CvxSolution solution = cvx_solve(rate < rate_hz ? resample(z, rate_hz, rate) : z, rate, o);
  if (rate < rate_hz) {
    // Back to the input's samples: the driver's density (per s) and the tonic, linearly.
    std::vector<double> t(solution.driver.size()), q(sc.size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / rate;
    for (std::size_t i = 0; i < q.size(); ++i)
      q[i] = std::min(static_cast<double>(i) / rate_hz, t.back());
    solution.driver = signal::interpolate_linear(t, solution.driver, q);
    solution.tonic = signal::interpolate_linear(t, solution.tonic, q);
  }
  if (!solution.converged) {
    io::fail_data(solution.rounding_stopped
                      ? "cvx: the QP did not converge: rounding took over its Newton matrix at "
                        "iteration " +
                            std::to_string(solution.iterations) + " (duality gap " +
                            io::format_general(solution.gap, 3) + ")"
                      : "cvx: the QP did not converge in " + std::to_string(o.max_iterations) +
                            " iterations");
  }
  Decomposition d;
  d.tau1_s = std::min(o.tau2_s, o.tau1_s);
  d.tau2_s = std::max(o.tau2_s, o.tau1_s);
  const double area = d.tau2_s - d.tau1_s;
  d.driver.resize(sc.size());
  d.tonic_uS.resize(sc.size());
  d.phasic_uS.resize(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) {
    d.driver[i] = solution.driver[i] * sd * area;
    d.tonic_uS[i] = solution.tonic[i] * sd + mean;
    d.phasic_uS[i] = sc[i] - d.tonic_uS[i];  // M q plus the residual e, as for every method
  }
  d.tonic_driver = deconvolve(d.tonic_uS, rate_hz, d.tau1_s, d.tau2_s, 0.2);
  d.scrs = find_scrs(d.driver, rate_hz, d.tau1_s, d.tau2_s, o.scr);
  d.qp_objective = solution.objective;
  d.solver_iterations = solution.iterations;
  return d;
}

}  // namespace saferoute::eda
