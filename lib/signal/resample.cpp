#include "signal/resample.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace saferoute::signal {

std::vector<double> uniform_grid(double t_begin, double t_end, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(t_begin) || !std::isfinite(t_end)) {
    throw std::invalid_argument("uniform_grid: rate must be positive and bounds finite");
  }
  std::vector<double> grid;
  if (t_end < t_begin) return grid;
  // A tolerance of 1e-9 periods keeps a bound that is itself a grid point.
  const auto first = static_cast<long long>(std::ceil(t_begin * rate_hz - 1e-9));
  const auto last = static_cast<long long>(std::floor(t_end * rate_hz + 1e-9));
  grid.reserve(static_cast<std::size_t>(std::max(0LL, last - first + 1)));
  for (long long k = first; k <= last; ++k) grid.push_back(static_cast<double>(k) / rate_hz);
  return grid;
}

double median_step(std::span<const double> t) {
  if (t.size() < 2) throw std::invalid_argument("median_step needs at least 2 samples");
  std::vector<double> steps(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) steps[i - 1] = t[i] - t[i - 1];
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  return *middle;
}

namespace {

void check_axis(std::span<const double> t, std::span<const double> v) {
  if (t.size() != v.size() || t.empty()) {
    throw std::invalid_argument("resampling needs equally long, non-empty t and v");
  }
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) throw std::invalid_argument("resampling needs strictly increasing t");
  }
}

// Index i with t[i] <= q <= t[i + 1] (i + 1 clamped to the last sample).
std::size_t segment_of(std::span<const double> t, double q) {
  const auto it = std::upper_bound(t.begin(), t.end(), q);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  return i == 0 ? 0 : std::min(i - 1, t.size() - 1);
}

double value_at(std::span<const double> t, std::span<const double> v, std::size_t i, double q) {
  if (i + 1 >= t.size()) return v.back();
  const double a = (q - t[i]) / (t[i + 1] - t[i]);
  return v[i] + a * (v[i + 1] - v[i]);
}

// Integral of the interpolant from t.front() to q (q inside the axis), given the cumulative
// trapezoid integral up to each sample.
double integral_to(std::span<const double> t, std::span<const double> v,
                   const std::vector<double>& cumulative, double q) {
  const std::size_t i = segment_of(t, q);
  return cumulative[i] + 0.5 * (v[i] + value_at(t, v, i, q)) * (q - t[i]);
}

}  // namespace

std::vector<double> interpolate_linear(std::span<const double> t, std::span<const double> v,
                                       std::span<const double> queries) {
  check_axis(t, v);
  std::vector<double> out(queries.size());
  std::size_t i = 0;
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const double q = queries[k];
    if (!(q >= t.front() && q <= t.back())) {
      throw std::invalid_argument("interpolate_linear: query outside the sampled range");
    }
    // segment_of(t, q): queries in increasing order walk on from the last one's segment.
    if (k > 0 && q < queries[k - 1]) {
      i = segment_of(t, q);
    } else {
      while (i + 1 < t.size() && t[i + 1] <= q) ++i;
    }
    out[k] = value_at(t, v, i, q);
  }
  return out;
}

std::vector<double> interval_mean(std::span<const double> t, std::span<const double> v,
                                  std::span<const double> queries, double window_s) {
  check_axis(t, v);
  if (!(window_s >= 0.0)) throw std::invalid_argument("interval_mean: negative window");
  std::vector<double> cumulative(t.size(), 0.0);
  for (std::size_t i = 1; i < t.size(); ++i) {
    cumulative[i] = cumulative[i - 1] + 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
  }
  std::vector<double> out(queries.size());
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const double q = queries[k];
    if (!(q >= t.front() && q <= t.back())) {
      throw std::invalid_argument("interval_mean: query outside the sampled range");
    }
    const double a = std::max(t.front(), q - 0.5 * window_s);
    const double b = std::min(t.back(), q + 0.5 * window_s);
    out[k] = (b - a) > 1e-12 * std::max(1.0, std::abs(q))
                 ? (integral_to(t, v, cumulative, b) - integral_to(t, v, cumulative, a)) / (b - a)
                 : value_at(t, v, segment_of(t, q), q);
  }
  return out;
}

}  // namespace saferoute::signal
