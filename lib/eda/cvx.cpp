#include "eda/cvx.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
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
    VectorXd y = VectorXd::Zero(v.size());
    for (Eigen::Index i = 2; i < v.size(); ++i) {
      y[i] += c[0] * v[i];
      y[i - 1] += c[1] * v[i];
      y[i - 2] += c[2] * v[i];
    }
    return y;
  }
  // Adds this' diag(w) this to a symmetric pentadiagonal matrix (main, first and second
  // subdiagonals indexed by their row).
  void add_gram(const VectorXd& w, VectorXd& d0, VectorXd& d1, VectorXd& d2) const {
    for (Eigen::Index i = 2; i < w.size(); ++i) {
      d0[i] += w[i] * c[0] * c[0];
      d0[i - 1] += w[i] * c[1] * c[1];
      d0[i - 2] += w[i] * c[2] * c[2];
      d1[i] += w[i] * c[0] * c[1];
      d1[i - 1] += w[i] * c[1] * c[2];
      d2[i] += w[i] * c[0] * c[2];
    }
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
    for (Eigen::Index i = 0; i < size(); ++i) {
      double* r = row(i);
      const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
      // The row holds L_ij D_j for the columns done so far, then L_ij.
      for (Eigen::Index j = fi; j < i; ++j) {
        const Eigen::Index k0 = std::max(fi, first_[static_cast<std::size_t>(j)]);
        const double* other = row(j);
        if (j - k0 == 2) {
          // The band's recurrence (most entries): r[j - 1], just made, enters last, so a
          // step waits for one multiplication and one subtraction.
          r[j] = (r[j] - r[j - 2] * other[j - 2]) - r[j - 1] * other[j - 1];
        } else {
          r[j] -= dot(r + k0, other + k0, j - k0);
        }
      }
      double diagonal = r[i];
      for (Eigen::Index j = fi; j < i; ++j) {
        const double u = r[j];
        r[j] = u * inverse_pivot_[static_cast<std::size_t>(j)];
        diagonal -= u * r[j];
      }
      if (!(diagonal > 0.0)) return false;
      r[i] = diagonal;
      inverse_pivot_[static_cast<std::size_t>(i)] = 1.0 / diagonal;
    }
    return true;
  }
  void solve(VectorXd& x) const {
    for (Eigen::Index i = 0; i < size(); ++i) {
      const Eigen::Index fi = first_[static_cast<std::size_t>(i)];
      x[i] -= dot(row(i) + fi, x.data() + fi, i - fi);
    }
    for (Eigen::Index i = 0; i < size(); ++i) x[i] *= inverse_pivot_[static_cast<std::size_t>(i)];
    for (Eigen::Index i = size() - 1; i >= 0; --i) {
      const double* r = row(i);
      const double xi = x[i];
      for (Eigen::Index k = first_[static_cast<std::size_t>(i)]; k < i; ++k) x[k] -= r[k] * xi;
    }
  }

 private:
  double* row(Eigen::Index i) { return values_.data() + base_[static_cast<std::size_t>(i)]; }
  const double* row(Eigen::Index i) const {
    return values_.data() + base_[static_cast<std::size_t>(i)];
  }
  std::vector<Eigen::Index> first_;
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

  // Factors H + A' diag(w) A for the constraint weights w = z / s.
  bool factor(const VectorXd& w) {
    ldl_->values() = constant_part_;
    VectorXd d0 = VectorXd::Zero(n_), d1 = VectorXd::Zero(n_), d2 = VectorXd::Zero(n_);
    a_.add_gram(w, d0, d1, d2);
    add_bands(d0, d1, d2);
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
      const auto r = [&](Eigen::Index i) {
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

// The largest step in (0, 1] that keeps v + step dv >= 0 on the constraint rows.
double step_to_boundary(const VectorXd& v, const VectorXd& dv) {
  double step = 1.0;
  for (Eigen::Index i = 2; i < v.size(); ++i) {
    if (dv[i] < 0.0) step = std::min(step, -v[i] / dv[i]);
  }
  return step;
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
  for (out.iterations = 0; out.iterations < o.max_iterations; ++out.iterations) {
    VectorXd gq, gc;
    const double objective = qp.gradient(q, c, gq, gc);
    const VectorXd a_z = qp.a().apply_transpose(z);
    const VectorXd rd = gq - a_z;                                 // dual residual (q)
    const VectorXd rp = qp.constraint_rows(qp.a().apply(q) - s);  // primal residual
    const double mu = s.dot(z) / rows;
    // Stop on a small duality gap with both residuals small against the size of the terms
    // they balance (the dual residual cancels A'z, whose terms reach 1e4 and more).
    const double dual_scale = 1.0 + a_z.lpNorm<Eigen::Infinity>() + gq.lpNorm<Eigen::Infinity>();
    const bool feasible = rd.lpNorm<Eigen::Infinity>() <= kFeasibility * dual_scale &&
                          gc.lpNorm<Eigen::Infinity>() <= kFeasibility * scale &&
                          rp.lpNorm<Eigen::Infinity>() <= kFeasibility * scale;
    out.gap = s.dot(z);
    if (feasible && (out.gap <= kAbsoluteGap || out.gap <= o.tolerance * std::abs(objective))) {
      out.converged = true;
      break;
    }
    const VectorXd w = qp.constraint_rows(z.cwiseQuotient(s));
    if (!qp.factor(w)) {
      // Rounding has taken over the Newton matrix: accept the point if it meets cvxopt's
      // own tests (coneqp, as cvxEDA runs it): residuals in 2-norm, the dual one relative
      // to the linear term's norm, both within its feastol; the gap within its abstol, or
      // relative to its objective, which lacks the constant 0.5 y'y, within reltol. (The
      // tests above are stricter: on a 1228 s recording at 1000 Hz rounding stopped the
      // QP at iteration 23 with a dual residual of 8.2e-6 against their 7.1e-6, which is
      // cvxopt's 3e-9 against 1e-7.)
      const double dual =
          std::sqrt(rd.squaredNorm() + gc.squaredNorm()) / std::max(1.0, qp.linear_norm());
      const bool cvxopt_feasible = dual <= kFeasibility && rp.norm() <= kFeasibility;
      out.converged = cvxopt_feasible && (out.gap <= kAbsoluteGap ||
                                          out.gap <= o.tolerance * std::abs(objective - constant));
      out.rounding_stopped = !out.converged;
      break;
    }
    // One Newton direction for the complementarity target rc (= the wanted s o z change).
    const auto direction = [&](const VectorXd& rc, VectorXd& dq, VectorXd& dc, VectorXd& ds,
                               VectorXd& dz) {
      const VectorXd sinv_rc = qp.constraint_rows(rc.cwiseQuotient(s));
      const VectorXd bq = -rd + qp.a().apply_transpose(sinv_rc - w.cwiseProduct(rp));
      qp.solve(bq, -gc, dq, dc);
      ds = qp.constraint_rows(qp.a().apply(dq) + rp);
      dz = qp.constraint_rows((rc - z.cwiseProduct(ds)).cwiseQuotient(s));
    };
    VectorXd dq, dc, ds, dz;
    direction(qp.constraint_rows(-s.cwiseProduct(z)), dq, dc, ds, dz);
    const double affine = std::min(step_to_boundary(s, ds), step_to_boundary(z, dz));
    const double mu_affine = (s + affine * ds).dot(z + affine * dz) / rows;
    const double sigma = std::pow(mu_affine / mu, 3);
    const VectorXd rc =
        qp.constraint_rows((-s.cwiseProduct(z) - ds.cwiseProduct(dz)).array() + sigma * mu);
    direction(rc, dq, dc, ds, dz);
    const double step = 0.99 * std::min(step_to_boundary(s, ds), step_to_boundary(z, dz));
    if (!std::isfinite(step) || !dq.allFinite() || !dc.allFinite()) break;  // not converged
    q += step * dq;
    c += step * dc;
    s = qp.constraint_rows(s + step * ds);
    z = qp.constraint_rows(z + step * dz);
  }
  const VectorXd phasic = qp.m().apply(q), driver = qp.a().apply(q), tonic = qp.basis().apply(c);
  out.phasic.assign(phasic.data(), phasic.data() + n);
  out.driver.assign(driver.data(), driver.data() + n);
  out.tonic.assign(tonic.data(), tonic.data() + n);
  out.drift = {c[0], c[1]};
  out.spline.assign(c.data() + 2, c.data() + c.size());
  VectorXd gq, gc;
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
