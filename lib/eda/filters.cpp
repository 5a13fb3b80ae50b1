#include "eda/filters.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "signal/resample.hpp"

#include <unsupported/Eigen/FFT>

namespace saferoute::eda {

std::vector<double> convolve_clamped(std::span<const double> x, std::span<const double> window) {
  const auto n = static_cast<std::ptrdiff_t>(x.size());
  const auto h = static_cast<std::ptrdiff_t>(window.size() / 2);
  std::vector<double> out(x.size());
  if (window.size() <= 257) {
    // Every output adds its terms in the order k = 0, 1, ... (the same bits whichever way
    // it is computed). The interior a block of outputs at a time with their sums in
    // registers: the block's outputs are independent chains, so the taps vectorise and
    // overlap (a sum per output ran at one add per latency; sums kept in memory cost a
    // load and a store per tap). Blocks of 64, then of 8 for what they leave.
    std::ptrdiff_t blocked = h;  // the blocks cover h .. blocked - 1
    const auto blocks = [&]<std::ptrdiff_t kBlock>() {
      for (; blocked + kBlock <= n - h; blocked += kBlock) {
        double sum[kBlock] = {};
        for (std::ptrdiff_t k = 0; k <= 2 * h; ++k) {
          const double wk = window[static_cast<std::size_t>(k)];
          const double* base = x.data() + blocked + h - k;
          for (std::ptrdiff_t j = 0; j < kBlock; ++j) sum[j] += wk * base[j];
        }
        std::copy(sum, sum + kBlock, out.data() + blocked);
      }
    };
    blocks.template operator()<64>();
    blocks.template operator()<8>();
    // The rest one output at a time: the ends, clamped, and the interior's last few.
    const auto one = [&](std::ptrdiff_t j) {
      double s = 0.0;
      for (std::ptrdiff_t k = 0; k <= 2 * h; ++k)
        s += window[static_cast<std::size_t>(k)] *
             x[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(j + h - k, 0, n - 1))];
      out[static_cast<std::size_t>(j)] = s;
    };
    for (std::ptrdiff_t j = 0; j < std::min(h, n); ++j) one(j);
    for (std::ptrdiff_t j = std::max(blocked, h); j < n; ++j) one(j);
    return out;
  }
  std::size_t size = 1;
  while (size < x.size() + 4 * static_cast<std::size_t>(h) + 1) size *= 2;
  std::vector<double> ext(size, 0.0), w(size, 0.0);
  for (std::ptrdiff_t i = 0; i < n + 2 * h; ++i)
    ext[static_cast<std::size_t>(i)] =
        x[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i - h, 0, n - 1))];
  std::copy(window.begin(), window.end(), w.begin());
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> fe, fw;
  fft.fwd(fe, ext);
  fft.fwd(fw, w);
  for (std::size_t i = 0; i < fe.size(); ++i) fe[i] *= fw[i];
  std::vector<double> full;
  fft.inv(full, fe);
  for (std::ptrdiff_t j = 0; j < n; ++j)
    out[static_cast<std::size_t>(j)] = full[static_cast<std::size_t>(j + 2 * h)];
  return out;
}

std::vector<double> gaussian_filter(std::span<const double> x, double rate_hz, double sd_s,
                                    int order) {
  const double sd = sd_s * rate_hz;  // in samples
  const int half = std::max(1, static_cast<int>(std::ceil(5.0 * sd)));
  std::vector<double> kernel(2 * half + 1);
  double sum = 0.0;
  for (int k = -half; k <= half; ++k) sum += std::exp(-0.5 * k * k / (sd * sd));
  for (int k = -half; k <= half; ++k) {
    const double g = std::exp(-0.5 * k * k / (sd * sd)) / sum;
    // d/dt and d^2/dt^2 of the Gaussian, in units of the signal per s and per s^2.
    const double u = k / sd;
    const double factor = order == 0   ? 1.0
                          : order == 1 ? -u / sd * rate_hz
                                       : (u * u - 1.0) / (sd * sd) * rate_hz * rate_hz;
    kernel[static_cast<std::size_t>(k + half)] = g * factor;
  }
  if (order == 2) {
    // The sampled second derivative has a small DC leak; remove it so constants map to 0.
    double leak = 0.0;
    for (double k : kernel) leak += k;
    for (double& k : kernel) k -= leak / static_cast<double>(kernel.size());
  }
  return convolve_clamped(x, kernel);
}

std::vector<double> resample(std::span<const double> x, double from_hz, double to_hz) {
  std::vector<double> source(x.begin(), x.end());
  if (to_hz < from_hz) {
    // exp(-2 pi^2 sd^2 f^2) = 0.01 at f = to_hz / 2.
    const double sd_s = std::sqrt(std::log(100.0) / 2.0) / M_PI / (to_hz / 2.0);
    source = gaussian_filter(x, from_hz, sd_s);
  }
  std::vector<double> t(x.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) / from_hz;
  const std::vector<double> grid = signal::uniform_grid(0.0, t.back(), to_hz);
  return signal::interpolate_linear(t, source, grid);
}

namespace {
// PCHIM's end slope from the end interval's secant d0 and the next one's d1 (widths h0, h1).
double three_point_slope(double h0, double h1, double d0, double d1) {
  const double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (!(s * d0 > 0.0)) return 0.0;
  if (d0 * d1 < 0.0 && std::abs(s) > 3.0 * std::abs(d0)) return 3.0 * d0;
  return s;
}
}  // namespace

std::vector<double> pchip(std::span<const double> t, std::span<const double> v,
                          std::span<const double> queries, PchipEnds ends, bool extrapolate) {
  const std::size_t n = t.size();
  if (n == 0 || v.size() != n) throw std::invalid_argument("pchip: knots");
  std::vector<double> out(queries.size());
  if (n == 1) {
    std::fill(out.begin(), out.end(), v[0]);
    return out;
  }
  std::vector<double> h(n - 1), delta(n - 1), slope(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = t[i + 1] - t[i];
    delta[i] = (v[i + 1] - v[i]) / h[i];
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (delta[i - 1] * delta[i] > 0.0) {  // weighted harmonic mean keeps monotone pieces
      const double w1 = 2.0 * h[i] + h[i - 1], w2 = h[i] + 2.0 * h[i - 1];
      slope[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
    }
  }
  if (ends == PchipEnds::three_point && n > 2) {
    slope[0] = three_point_slope(h[0], h[1], delta[0], delta[1]);
    slope[n - 1] = three_point_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
  } else {
    slope[0] = delta[0];
    slope[n - 1] = delta[n - 2];
  }
  std::vector<double> inverse_h(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) inverse_h[k] = 1.0 / h[k];
  const auto value = [&](std::size_t i, double query) {
    const double x = extrapolate ? query : std::clamp(query, t[0], t[n - 1]);
    const double s = (x - t[i]) * inverse_h[i];
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * v[i] + h10 * h[i] * slope[i] + h01 * v[i + 1] + h11 * h[i] * slope[i + 1];
  };
  // Counted rather than std::is_sorted, whose early exit keeps it from vectorising.
  std::size_t out_of_order = 0;
  for (std::size_t q = 1; q < queries.size(); ++q)
    out_of_order += !(queries[q] >= queries[q - 1]) ? 1 : 0;
  if (out_of_order == 0) {
    // Interval by interval over the queries it holds: the inner loop vectorises.
    std::size_t q = 0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      std::size_t end = queries.size();
      if (i + 2 < n)
        end = std::lower_bound(queries.begin() + q, queries.end(), t[i + 1]) - queries.begin();
      for (std::size_t j = q; j < end; ++j) out[j] = value(i, queries[j]);
      q = end;
    }
    return out;
  }
  // Else the interval is found by walking from the previous query's.
  std::size_t i = 0;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const double x = extrapolate ? queries[q] : std::clamp(queries[q], t[0], t[n - 1]);
    while (i + 2 < n && x >= t[i + 1]) ++i;
    while (i > 0 && x < t[i]) --i;
    out[q] = value(i, queries[q]);
  }
  return out;
}

}  // namespace saferoute::eda
