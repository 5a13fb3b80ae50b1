#include "eda/compare.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace saferoute::eda {

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  const auto end_a = a.begin() + static_cast<long>(n), end_b = b.begin() + static_cast<long>(n);
  const double ma = std::accumulate(a.begin(), end_a, 0.0) / static_cast<double>(n);
  const double mb = std::accumulate(b.begin(), end_b, 0.0) / static_cast<double>(n);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(n));
}

std::vector<double> at_10hz(const std::vector<double>& x, double rate_hz) {
  std::vector<double> out;
  const double cell = rate_hz / 10.0;
  for (std::size_t k = 0; static_cast<double>(k + 1) * cell <= static_cast<double>(x.size()); ++k) {
    const auto lo = static_cast<long>(std::ceil(static_cast<double>(k) * cell));
    const auto hi = static_cast<long>(std::ceil(static_cast<double>(k + 1) * cell));
    out.push_back(std::accumulate(x.begin() + lo, x.begin() + hi, 0.0) /
                  static_cast<double>(hi - lo));
  }
  return out;
}

}  // namespace saferoute::eda
