#include "eda/ledalab.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>

#include "eda/filters.hpp"
#include "io/error.hpp"

namespace saferoute::eda {
namespace {

constexpr double kSmoothWindow_s = 0.2 * 8.0;  // Ledalab: smoothwin 0.2 s is the s.d.
constexpr double kKernelCut = 1e-5;            // of the kernel before normalisation
constexpr double kSigPeak = 0.001;
constexpr double kGrid_s = 10.0;    // tonic knots ...
constexpr double kWindow_s = 20.0;  // ... from the inter-impulse driver within this window
constexpr double kDecimatedMaxSamples = 3000.0, kDecimatedMinRate = 4.0;
// A deconvolved driver beyond this (uS/s) has diverged: skin conductance is below 100 uS.
constexpr double kStableDriver_uS_s = 1e4;

// The sampled Bateman kernel h(k) = (a^k - b^k) / sum, k = 1 .. length, a = exp(-dt/tau2),
// b = exp(-dt/tau1), cut after its maximum where c (a^k - b^k) <= 1e-5 with Ledalab's
// c = 1 / ((tau2 - tau1) round(rate)).
struct CutKernel {
  double a = 0.0, b = 0.0, a_cut = 0.0, b_cut = 0.0;  // a^length, b^length
  std::size_t length = 0;
  double sum = 0.0, peak = 0.0;
};

CutKernel cut_kernel(double tau1, double tau2, double rate, std::size_t available) {
  CutKernel k;
  k.a = std::exp(-1.0 / (rate * tau2));
  k.b = std::exp(-1.0 / (rate * tau1));
  const double c = 1.0 / ((tau2 - tau1) * std::round(rate));
  double ak = 1.0, bk = 1.0, best = -1.0;
  bool after_peak = false;
  for (std::size_t i = 1; i <= available; ++i) {
    ak *= k.a;
    bk *= k.b;
    const double v = ak - bk;
    if (after_peak && c * v <= kKernelCut) break;
    if (v > best) {
      best = v;
    } else {
      after_peak = true;
      if (c * v <= kKernelCut) break;
    }
    k.sum += v;
    k.length = i;
    k.a_cut = ak;
    k.b_cut = bk;
  }
  k.peak = best / k.sum;
  return k;
}

// x, padded after its end by length - 1 copies of its last value, deconvolved by the
// kernel as Octave's deconv does it: b of length x.size() with x = conv(b, h) over those
// samples (the padding is never reached, so it is not made), from b[first] on. Octave's
// recursion divides by the first tap at each sample; with the kernel a difference of two
// geometric sequences it is, exactly, an FIR filter of c, out[m] = (c[m] - (a + b) c[m-1]
// + a b c[m-2]) / (a - b), where c is sum(h) x with the cut tail's correction, a recursion
// that reaches back `length` samples only: c[m] = sum(h) x[m] + alpha c[m-length] + beta
// c[m-length-1]. (With U_a, U_b the geometric series of b, U_b - U_a = -c at every
// sample.) No short dependency chain is left, so both loops vectorise.
std::vector<double> deconvolve(const std::vector<double>& x, const CutKernel& k,
                               std::size_t first) {
  const std::size_t n = x.size(), lag = k.length;
  const double r = 1.0 / (k.a - k.b);
  const double alpha = r * (k.a * k.a_cut - k.b * k.b_cut),
               beta = -r * k.a * k.b * (k.a_cut - k.b_cut);
  std::vector<double> c(n);
  for (std::size_t m = 0; m < n; ++m) c[m] = k.sum * x[m];
  if (lag < n) c[lag] += alpha * c[0];
  // Blocks of `lag` samples read only the block before them (so the two pointers do not
  // overlap, and the loop vectorises).
  for (std::size_t start = lag + 1; start < n; start += lag) {
    const std::size_t count = std::min(n, start + lag) - start;
    double* __restrict to = c.data() + start;
    const double* __restrict from = c.data() + start - lag - 1;
    for (std::size_t j = 0; j < count; ++j) to[j] += alpha * from[j + 1] + beta * from[j];
  }
  std::vector<double> out(n - first);
  const double ab = k.a * k.b, sum_ab = k.a + k.b;
  std::size_t m = first;
  if (m == 0 && m < n) out[m++ - first] = r * c[0];
  if (m == 1 && m < n) out[m++ - first] = r * (c[1] - sum_ab * c[0]);
  for (; m < n; ++m) out[m - first] = r * (c[m] - sum_ab * c[m - 1] + ab * c[m - 2]);
  return out;
}

// y[n] = sum_k h(k) x[n - k], x[j < 0] = x[0]: Ledalab's tonic data from its tonic driver,
// by the two geometric series of x kept per sample, so that a change of x from some sample
// on is followed by recomputing y from that sample only.
struct DelayedConvolution {
  const CutKernel& k;
  std::vector<double> x, va, vb, y;
  double va_rest = 0.0, vb_rest = 0.0;  // the series of the constant x[0] before the start

  // va[i] = a (x[i-1] + va[i-1]), va[0] = va_rest, and vb likewise with b, over from .. to.
  // Four steps at once, v[i] = c^4 v[i-4] + c x[i-1] + ... + c^4 x[i-4], and both series
  // in one loop, so that eight chains of dependent operations overlap (one step at a time
  // waits for the last at every sample).
  void geometric_series(std::size_t from, std::size_t to) {
    std::size_t i = from;
    if (i == 0) va[0] = va_rest, vb[0] = vb_rest, ++i;
    for (const std::size_t head = std::min(to + 1, i + 3); i < head; ++i) {
      va[i] = k.a * (x[i - 1] + va[i - 1]);
      vb[i] = k.b * (x[i - 1] + vb[i - 1]);
    }
    const double a = k.a, a2 = a * a, a3 = a2 * a, a4 = a2 * a2;
    const double b = k.b, b2 = b * b, b3 = b2 * b, b4 = b2 * b2;
    for (; i <= to; ++i) {
      va[i] = a4 * va[i - 4] + (a * x[i - 1] + a2 * x[i - 2] + a3 * x[i - 3] + a4 * x[i - 4]);
      vb[i] = b4 * vb[i - 4] + (b * x[i - 1] + b2 * x[i - 2] + b3 * x[i - 3] + b4 * x[i - 4]);
    }
  }

  DelayedConvolution(const CutKernel& kernel, std::vector<double> input)
      : k(kernel), x(std::move(input)), va(x.size()), vb(x.size()), y(x.size()) {
    run(0, x.size() - 1);
  }
  // Recomputes y[from .. to] (x before `from` unchanged since the last run over it).
  void run(std::size_t from, std::size_t to) {
    if (from == 0) {
      va_rest = x[0] * k.a / (1.0 - k.a);
      vb_rest = x[0] * k.b / (1.0 - k.b);
    }
    geometric_series(from, to);
    // The outputs in a loop of their own, which vectorises.
    const std::size_t lagged = std::max(from, std::min(to + 1, k.length));
    for (std::size_t i = from; i < lagged; ++i)
      y[i] = (va[i] - k.a_cut * va_rest - vb[i] + k.b_cut * vb_rest) / k.sum;
    for (std::size_t i = lagged; i <= to; ++i)
      y[i] = (va[i] - k.a_cut * va[i - k.length] - vb[i] + k.b_cut * vb[i - k.length]) / k.sum;
  }
};

// The ramp Ledalab puts before the signal: a Bateman response (onset 5 s, tau 2 and 40 s)
// smoothed by a Gaussian of s.d. 0.4 s, from its first non-zero sample to one sample past
// its maximum, scaled to end at the signal's first value.
std::vector<double> ramp(double rate, double first, std::size_t samples) {
  const double sr = std::round(rate);
  const auto half = static_cast<std::ptrdiff_t>(std::ceil(sr * 0.4 * 4.0));
  // The smoothed response is unimodal with its maximum near 11.3 s: 30 s of it suffice.
  const auto count = static_cast<std::ptrdiff_t>(std::min<double>(
      static_cast<double>(samples), std::ceil(30.0 * rate) + static_cast<double>(half)));
  std::vector<double> response(static_cast<std::size_t>(count));
  const double c = 1.0 / ((40.0 - 2.0) * sr);
  for (std::ptrdiff_t j = 0; j < count; ++j) {
    const double x = static_cast<double>(j + 1) / rate - 5.0;
    response[static_cast<std::size_t>(j)] =
        x > 0.0 ? c * (std::exp(-x / 40.0) - std::exp(-x / 2.0)) : 0.0;
  }
  std::vector<double> g(static_cast<std::size_t>(2 * half + 1));
  for (std::ptrdiff_t i = -half; i <= half; ++i) {
    const double z = static_cast<double>(i) / (0.4 * sr);
    g[static_cast<std::size_t>(i + half)] = std::exp(-0.5 * z * z);
  }
  std::vector<double> smoothed = convolve_clamped(response, g);
  // Exact zeros where the window holds no response yet: the ramp starts after them.
  const auto onset =
      std::find_if(response.begin(), response.end(), [](double v) { return v != 0.0; }) -
      response.begin();
  for (std::ptrdiff_t j = 0; j < std::min<std::ptrdiff_t>(onset - half, count); ++j)
    smoothed[static_cast<std::size_t>(j)] = 0.0;
  const auto top = static_cast<std::size_t>(std::max_element(smoothed.begin(), smoothed.end()) -
                                            smoothed.begin());
  if (top + 1 >= smoothed.size())
    io::fail_data("the recording is too short for Ledalab's criterion (at least 12 s)");
  std::vector<double> out;
  for (std::size_t j = 0; j <= top + 1; ++j) {
    if (smoothed[j] != 0.0) out.push_back(smoothed[j] / smoothed[top + 1] * first);
  }
  return out;
}

// Octave's get_peaks: alternating troughs and peaks (1-based sample indices), a trough
// first and last. A flat step counts as a change of slope, as there.
void get_peaks(const std::vector<double>& x, std::vector<std::size_t>& troughs,
               std::vector<std::size_t>& peaks) {
  troughs.clear();
  peaks.clear();
  const std::size_t n = x.size();
  std::size_t start = 0;  // 1-based index into the differences
  for (std::size_t i = 1; i < n; ++i) {
    if (x[i] != x[i - 1]) {
      start = i;
      break;
    }
  }
  if (start == 0) return;
  auto sign = [&](std::size_t i) {  // of difference i (1-based): x(i+1) - x(i)
    const double d = x[i] - x[i - 1];
    return d > 0.0 ? 1 : (d < 0.0 ? -1 : 0);
  };
  std::vector<std::size_t> turns{0};  // turns[0]: the trough before a first rise, if any
  int current = sign(start);
  for (std::size_t i = start + 1; i < n; ++i) {
    if (sign(i) != current) {
      turns.push_back(i);
      current = -current;
    }
  }
  if (turns.size() == 1) return;  // only rising or only falling
  if (sign(start) == 1) {
    std::size_t lowest = start;
    for (std::size_t i = start; i < turns[1]; ++i)
      if (x[i - 1] < x[lowest - 1]) lowest = i;
    turns[0] = lowest;
  }
  const std::size_t used = turns.size() - (turns[0] == 0 ? 1 : 0);
  if (used % 2 == 0) turns.push_back(n);  // end on a trough
  std::vector<std::size_t> kept(turns.begin() + (turns[0] == 0 ? 1 : 0), turns.end());
  if (!std::is_sorted(kept.begin(), kept.end())) std::sort(kept.begin(), kept.end());
  for (std::size_t i = 0; i < kept.size(); ++i) (i % 2 == 0 ? troughs : peaks).push_back(kept[i]);
}

// The impulses: peaks that rise more than sigc above a neighbouring trough, with the
// troughs before and after each (1-based).
struct Impulses {
  std::vector<std::size_t> before, after, peak;
};
Impulses significant_peaks(const std::vector<double>& x, double sigc) {
  std::vector<std::size_t> troughs, peaks;
  get_peaks(x, troughs, peaks);
  Impulses out;
  // get_peaks alternates them: trough i, peak i, trough i + 1.
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    const double v = x[peaks[i] - 1];
    if (!(std::max(v - x[troughs[i] - 1], v - x[troughs[i + 1] - 1]) > sigc)) continue;
    out.peak.push_back(peaks[i]);
    out.before.push_back(troughs[i]);
    out.after.push_back(troughs[i + 1]);
  }
  return out;
}

// Octave's time_idx: the first time >= t0, or the one before it if that is closer.
std::size_t time_index(const std::vector<double>& t, double t0) {
  const auto it = std::lower_bound(t.begin(), t.end(), t0);
  if (it == t.end()) return t.size() - 1;
  auto i = static_cast<std::size_t>(it - t.begin());
  if (i > 0 && std::abs(t0 - t[i - 1]) < std::abs(t0 - t[i])) --i;
  return i;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

struct Tonic {
  std::vector<double> knots_t, knots_v;
};

// max(f(j)) over j = from .. to, in eight running maxima (one ran at a compare per
// latency); a maximum does not depend on the order, so it is the same number.
template <typename Term>
double largest_over(std::size_t from, std::size_t to, Term f) {
  constexpr std::size_t kLanes = 8;
  double most[kLanes];
  std::fill(most, most + kLanes, -INFINITY);
  std::size_t j = from;
  for (; j + kLanes <= to + 1; j += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) most[l] = std::max(most[l], f(j + l));
  for (; j <= to; ++j) most[0] = std::max(most[0], f(j));
  return *std::max_element(most, most + kLanes);
}

// max(y[j] - d[j]) over j = from .. to.
double largest_excess(const std::vector<double>& y, const std::vector<double>& d, std::size_t from,
                      std::size_t to) {
  return largest_over(from, to, [&](std::size_t j) { return y[j] - d[j]; });
}

// sdeco_interimpulsefit: the tonic driver's knots from the smoothed driver `s` of signal
// `d` at times t (s), with the impulses found in s.
Tonic interimpulse_fit(const std::vector<double>& t, const std::vector<double>& d,
                       const std::vector<double>& s, const Impulses& imp, double rate,
                       const CutKernel& kernel) {
  // Ledalab's list of inter-impulse samples, as how often each sample is in it (before[1]
  // is listed twice: once on its own, once in the first gap). Read in time order, a sample
  // as often as it is listed, it is Ledalab's list sorted (t increases with the index, and
  // equal entries are the same sample).
  std::vector<std::uint8_t> listed(t.size(), 0);
  if (imp.peak.size() > 2) {
    ++listed[imp.before[1] - 1];
    for (std::size_t i = 0; i + 1 < imp.peak.size(); ++i)
      for (std::size_t j = imp.after[i]; j <= imp.before[i + 1]; ++j) ++listed[j - 1];
    const double end = static_cast<double>(s.size()) - rate;
    for (std::size_t j = imp.after.back(); static_cast<double>(j) <= end; ++j) ++listed[j - 1];
  } else {
    for (std::size_t j = 0; j < t.size(); ++j) listed[j] = t[j] > 0.0 ? 1 : 0;
  }
  Tonic tonic;
  const double last = t[t.size() - 2];
  for (double g = 0.0; g <= last * (1.0 + 1e-12); g += kGrid_s) tonic.knots_t.push_back(g);
  tonic.knots_t.push_back(t.back());
  const std::size_t m = tonic.knots_t.size();
  for (std::size_t i = 0; i < m; ++i) {
    const double g = tonic.knots_t[i];
    // The window (low, high] of the knot; the last one's is (low, high) (Ledalab's).
    double low = g - kWindow_s / 2.0, high = g + kWindow_s / 2.0;
    if (i == 0) low = 1.0, high = g + kWindow_s;
    if (i == m - 1) low = g - kWindow_s, high = t.back() - 1.0;
    const auto from =
        static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), low) - t.begin());
    const auto to = static_cast<std::size_t>(
        (i == m - 1
             ? std::lower_bound(t.begin() + static_cast<std::ptrdiff_t>(from), t.end(), high)
             : std::upper_bound(t.begin() + static_cast<std::ptrdiff_t>(from), t.end(), high)) -
        t.begin());
    // The mean of the listed samples in the window, in Ledalab's order (the same sums).
    double level = 0.0;
    std::size_t count = 0;
    for (std::size_t j = from; j < to; ++j) {
      for (std::uint8_t c = 0; c < listed[j]; ++c) level += s[j];
      count += listed[j];
    }
    if (count > 2) {
      level /= static_cast<double>(count);
    } else {
      level = median_of({s.begin() + static_cast<std::ptrdiff_t>(from),
                         s.begin() + static_cast<std::ptrdiff_t>(to)});
    }
    tonic.knots_v.push_back(std::min(level, d[time_index(t, g)]));
  }
  // Lowered pairwise, from the last interval to the first, where the tonic data rise
  // above the signal. pchip changes within two knots of a lowered pair, and the checks
  // go backwards: the tonic is recomputed from two knots before the pair to its start.
  std::vector<std::size_t> at(m);
  for (std::size_t i = 0; i < m; ++i) at[i] = time_index(t, tonic.knots_t[i]);
  DelayedConvolution data(kernel, pchip(tonic.knots_t, tonic.knots_v, t, PchipEnds::three_point));
  for (std::size_t i = m - 1; i-- > 0;) {
    const double most = largest_excess(data.y, d, at[i], at[i + 1]);
    if (!(most > 2.220446049250313e-16)) continue;
    tonic.knots_v[i] -= most;
    tonic.knots_v[i + 1] -= most;
    if (i == 0) continue;  // no interval is checked after the first
    const std::size_t from = at[i >= 2 ? i - 2 : 0], to = at[i];
    const std::vector<double> piece =
        pchip(tonic.knots_t, tonic.knots_v, std::span<const double>(t.data() + from, to - from + 1),
              PchipEnds::three_point);
    std::copy(piece.begin(), piece.end(), data.x.begin() + static_cast<std::ptrdiff_t>(from));
    data.run(from, to);
  }
  return tonic;
}

// The deconvolved signal (Ledalab's driverSC) over the signal's own samples, and the
// kernel (sampled over the signal and its ramp). `x` is the ramp and then the signal.
struct Deconvolved {
  std::vector<double> driver;
  CutKernel kernel;
};
Deconvolved deconvolved(const std::vector<double>& x, std::size_t ramp, double rate, double tau1,
                        double tau2) {
  Deconvolved out{{}, cut_kernel(tau1, tau2, rate, x.size())};
  out.driver = deconvolve(x, out.kernel, ramp);
  return out;
}

int smoothing_width(double rate) {
  return static_cast<int>(std::round(std::min(kSmoothWindow_s, 3.0) * rate));
}

// The run lengths and the negative part of a phasic driver: succnz and the RMS.
LedalabCriterion criterion_of(const std::vector<double>& p, double rate) {
  LedalabCriterion c;
  const double crit =
      std::max(0.01, largest_over(0, p.size() - 1, [&](std::size_t j) { return p[j]; }) / 20.0);
  // The run's length counted in an integer (a double's add waits on the last one; the
  // count is exact either way), and a run of 0, which adds 0, skipped with its division.
  double squares = 0.0, negative = 0.0;
  std::size_t run = 0;
  const auto end_run = [&] {
    const double seconds = static_cast<double>(run) / rate;
    squares += seconds * seconds;
    run = 0;
  };
  for (double v : p) {
    if (std::abs(v) > crit) {
      ++run;
    } else if (run > 0) {
      end_run();
    }
    if (v < 0.0) negative += v * v;
  }
  end_run();
  const double n = static_cast<double>(p.size());
  c.discreteness = squares / (n / rate);
  c.negativity = std::sqrt(negative / n);
  return c;
}

}  // namespace

std::vector<double> ledalab_smooth(const std::vector<double>& x, int width) {
  if (width < 1 || x.empty()) return x;
  const int w = width / 2 * 2, half = w / 2;
  const double sd = w / 8.0;
  std::vector<double> window(static_cast<std::size_t>(w + 1));
  for (int k = 0; k <= w; ++k) {
    const double z = (k - half) / sd;
    window[static_cast<std::size_t>(k)] = std::exp(-0.5 * z * z);
  }
  const double total = std::accumulate(window.begin(), window.end(), 0.0);
  for (double& v : window) v /= total;
  return convolve_clamped(x, window);
}

std::vector<TroughToPeak> ledalab_trough_to_peak(const std::vector<double>& sc, double rate) {
  const std::vector<double> s = ledalab_smooth(sc, static_cast<int>(std::lround(0.5 * rate)));
  std::vector<std::size_t> troughs, peaks;
  get_peaks(s, troughs, peaks);
  std::vector<TroughToPeak> out;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    out.push_back({static_cast<double>(troughs[i] - 1) / rate,
                   static_cast<double>(peaks[i] - 1) / rate, s[peaks[i] - 1] - s[troughs[i] - 1]});
  }
  return out;
}

LedalabEvaluator::LedalabEvaluator(const std::vector<double>& sc, double rate) : rate_(rate) {
  // The decimated copy: every f-th sample, f the least non-trivial divisor of round(rate)
  // that leaves fewer than 3000 samples at 4 Hz or more (else the largest such divisor).
  const auto whole = static_cast<long>(std::round(rate));
  long factor = 1;
  for (long f = 2; f < whole; ++f) {
    if (whole % f != 0 || static_cast<double>(whole / f) < kDecimatedMinRate) continue;
    factor = f;
    if (static_cast<double>(sc.size()) / static_cast<double>(f) < kDecimatedMaxSamples) break;
  }
  if (static_cast<double>(sc.size()) <= kDecimatedMaxSamples) factor = 1;
  for (std::size_t i = 0; i < sc.size(); i += static_cast<std::size_t>(factor)) {
    d_.push_back(sc[i]);
    t_.push_back(static_cast<double>(i) / rate);
  }
  low_rate_ = rate / static_cast<double>(factor);
  if (t_.size() < 3 || t_.back() < 3.0 * kGrid_s)
    io::fail_data("the recording is too short for Ledalab's criterion (at least 30 s)");
  t_full_.resize(sc.size());
  for (std::size_t i = 0; i < sc.size(); ++i) t_full_[i] = static_cast<double>(i) / rate;
  // Each copy after its ramp, once: the deconvolution's input at every tau.
  low_ = ramp(low_rate_, d_.front(), d_.size());
  low_ramp_ = low_.size();
  low_.insert(low_.end(), d_.begin(), d_.end());
  full_ = ramp(rate, sc.front(), sc.size());
  full_ramp_ = full_.size();
  full_.insert(full_.end(), sc.begin(), sc.end());
}

LedalabCriterion LedalabEvaluator::operator()(double tau1, double tau2, bool full_rate) const {
  // Ledalab's limits on tau.
  tau1 = std::clamp(tau1, 0.001, 10.0);
  tau2 = std::clamp(tau2, 0.001, 20.0);
  if (tau2 < tau1) std::swap(tau1, tau2);
  if (std::abs(tau1 - tau2) < 0.01) tau2 += 0.01;
  Deconvolved low = deconvolved(low_, low_ramp_, low_rate_, tau1, tau2);
  const std::vector<double> low_driver = ledalab_smooth(low.driver, smoothing_width(low_rate_));
  const double sigc = std::max(0.1, kSigPeak / low.kernel.peak * 10.0);
  const Tonic tonic = interimpulse_fit(t_, d_, low_driver, significant_peaks(low_driver, sigc),
                                       low_rate_, low.kernel);
  LedalabCriterion c, low_terms;
  c.tau1_s = tau1;
  c.tau2_s = tau2;
  c.analysis_rate_hz = low_rate_;
  {
    std::vector<double> phasic = std::move(low.driver);  // not needed after this
    const std::vector<double> tonic_driver =
        pchip(tonic.knots_t, tonic.knots_v, t_, PchipEnds::three_point, true);
    for (std::size_t i = 0; i < phasic.size(); ++i) phasic[i] -= tonic_driver[i];
    low_terms = criterion_of(ledalab_smooth(phasic, smoothing_width(low_rate_)), low_rate_);
    c.decimated_compound = low_terms.compound();
  }
  if (!full_rate) return c;
  // The full rate, with that tonic driver (extrapolated past the last knot, as ppval does).
  const std::vector<double> tonic_driver =
      pchip(tonic.knots_t, tonic.knots_v, t_full_, PchipEnds::three_point, true);
  std::vector<double> phasic = deconvolved(full_, full_ramp_, rate_, tau1, tau2).driver;
  for (std::size_t i = 0; i < phasic.size(); ++i) phasic[i] -= tonic_driver[i];
  // Deconvolution by the cut kernel is an unstable recursion at high rates: the rise of
  // the kernel, sampled finely, puts roots of its polynomial outside the unit circle (at
  // 1000 Hz Ledalab's own driver grows without bound). There the full-rate figure means
  // nothing, and the decimated copy's stands for it.
  double largest = 0.0;
  for (double v : phasic) largest = std::max(largest, std::abs(v));
  c.full_rate = std::isfinite(largest) && largest <= kStableDriver_uS_s;
  const LedalabCriterion full =
      c.full_rate ? criterion_of(ledalab_smooth(phasic, smoothing_width(rate_)), rate_) : low_terms;
  c.discreteness = full.discreteness;
  c.negativity = full.negativity;
  return c;
}

LedalabCriterion ledalab_criterion(const std::vector<double>& sc, double rate, double tau1,
                                   double tau2, bool full_rate) {
  return LedalabEvaluator(sc, rate)(tau1, tau2, full_rate);
}

}  // namespace saferoute::eda
