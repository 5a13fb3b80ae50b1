#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "signal/local_polynomial.hpp"
#include "signal/resample.hpp"
#include "signal/statistics.hpp"

using namespace saferoute::signal;

namespace {
std::vector<double> sampled(double rate, double t0, double t1) {
  std::vector<double> t;
  for (double k = std::ceil(t0 * rate); k / rate <= t1; ++k) t.push_back(k / rate);
  return t;
}
}  // namespace

TEST_CASE("uniform_grid holds the multiples of the period", "[signal]") {
  const auto g = uniform_grid(0.95, 1.3, 10.0);
  REQUIRE(g.size() == 4);
  CHECK(g.front() == Approx(1.0));
  CHECK(g.back() == Approx(1.3));
  CHECK(uniform_grid(2.0, 1.0, 10.0).empty());
  CHECK(uniform_grid(0.0, 1.0, 4.0).size() == 5);  // both ends included
}

TEST_CASE("median_step is the period, whatever the pauses", "[signal]") {
  // 10 Hz with two long pauses: the mean step would be 0.6 s.
  const std::vector<double> t{0.0, 0.1, 0.2, 2.2, 2.3, 2.4, 4.4, 4.5};
  CHECK(median_step(t) == Approx(0.1));
  CHECK(median_step(std::vector<double>{1.0, 1.5}) == Approx(0.5));
  CHECK_THROWS_AS(median_step(std::vector<double>{1.0}), std::invalid_argument);
}

TEST_CASE("interpolate_linear is exact on lines and rejects extrapolation", "[signal]") {
  const std::vector<double> t{0.0, 0.7, 1.0, 2.5};
  std::vector<double> v;
  for (double x : t) v.push_back(3.0 * x - 1.0);
  // In order, and out of order (queries in order walk on from the last one's segment).
  for (const std::vector<double>& q : {std::vector<double>{0.0, 0.35, 0.7, 1.9, 2.5, 2.5},
                                       std::vector<double>{2.5, 0.7, 1.9, 0.0, 1.0, 0.35}}) {
    const auto out = interpolate_linear(t, v, q);
    for (std::size_t i = 0; i < q.size(); ++i) CHECK(out[i] == Approx(3.0 * q[i] - 1.0));
  }
  const std::vector<double> q{0.0, 0.35, 1.9, 2.5};
  CHECK_THROWS_AS(interpolate_linear(t, v, std::vector<double>{2.6}), std::invalid_argument);
  CHECK_THROWS_AS(interpolate_linear(std::vector<double>{0, 0}, std::vector<double>{1, 2}, q),
                  std::invalid_argument);
}

TEST_CASE("interval_mean keeps pulse areas when downsampling", "[signal]") {
  // A Gaussian pulse (s.d. 0.02 s, area 2) at 1000 Hz, averaged onto a 10 Hz grid: the
  // grid's sum times the period is the area (exact up to the trapezoid rule's error).
  const auto t = sampled(1000.0, 0.0, 10.0);
  std::vector<double> v;
  for (double x : t)
    v.push_back(2.0 / (0.02 * std::sqrt(2 * std::numbers::pi)) *
                std::exp(-0.5 * std::pow((x - 5.03) / 0.02, 2)));
  const auto grid = uniform_grid(0.0, 10.0, 10.0);
  const auto mean = interval_mean(t, v, grid, 0.1);
  double area = 0.0;
  for (double m : mean) area += m * 0.1;
  CHECK(area == Approx(2.0).epsilon(1e-4));
  // Point sampling would miss most of a narrow pulse between grid points.
  const auto points = interpolate_linear(t, v, grid);
  double point_area = 0.0;
  for (double p : points) point_area += p * 0.1;
  CHECK(std::abs(point_area - 2.0) > 0.01);
  // On a line the interior means equal the line at the centre.
  std::vector<double> line;
  for (double x : t) line.push_back(0.5 * x + 1.0);
  const auto line_mean = interval_mean(t, line, std::vector<double>{3.0, 7.45}, 0.5);
  CHECK(line_mean[0] == Approx(2.5));
  CHECK(line_mean[1] == Approx(4.725));
}

TEST_CASE("local polynomial fit: exact on polynomials up to its degree", "[signal]") {
  const auto t = sampled(90.0, 0.0, 5.0);
  std::vector<double> line, parabola;
  for (double x : t) {
    line.push_back(4.0 * x - 2.0);
    parabola.push_back(0.5 * x * x - x + 3.0);
  }
  const std::vector<double> q{0.0, 1.234, 2.5, 5.0};  // ends too (one-sided windows)
  const auto fl = local_polynomial_fit(t, line, q, {0.25, 1});
  const auto fp = local_polynomial_fit(t, parabola, q, {0.25, 2});
  for (std::size_t i = 0; i < q.size(); ++i) {
    CHECK(fl.value[i] == Approx(4.0 * q[i] - 2.0).margin(1e-9));
    CHECK(fl.rate[i] == Approx(4.0).margin(1e-9));
    CHECK(fp.value[i] == Approx(0.5 * q[i] * q[i] - q[i] + 3.0).margin(1e-9));
    CHECK(fp.rate[i] == Approx(q[i] - 1.0).margin(1e-9));
  }
}

TEST_CASE("local polynomial fit: velocity on a circle and under tracker noise", "[signal]") {
  // A circle of radius 10 m at 5 m/s, tracked at 90 Hz. The quadratic fit's slope bias is
  // x''' h^2 / 10 for a continuous uniform window (v^3 / R^2 * h^2 / 10 = 7.8e-3 m/s at
  // most); 45 discrete samples raise the factor 1/10 by 4.5%, hence the 10% margin.
  const double radius = 10.0, speed = 5.0, omega = speed / radius, h = 0.25;
  const auto t = sampled(90.0, 0.0, 20.0);
  std::vector<double> x, x_noisy;
  std::mt19937_64 engine(42);
  std::normal_distribution<double> noise(0.0, 0.002);  // 2 mm per axis
  for (double s : t) {
    x.push_back(radius * std::cos(omega * s));
    x_noisy.push_back(x.back() + noise(engine));
  }
  const auto q = uniform_grid(1.0, 19.0, 10.0);
  const auto clean = local_polynomial_fit(t, x, q, {h, 2});
  const auto noisy = local_polynomial_fit(t, x_noisy, q, {h, 2});
  const double bias_bound = std::pow(speed, 3) / (radius * radius) * h * h / 10.0;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double truth = -speed * std::sin(omega * q[i]);
    CHECK(std::abs(clean.rate[i] - truth) <= bias_bound * 1.1);
    CHECK(std::abs(clean.value[i] - radius * std::cos(omega * q[i])) < 1e-3);
    sum_sq += std::pow(noisy.rate[i] - truth, 2);
  }
  // Noise: the slope of a fit to n = 45 points over +-h has s.d. sigma / sqrt(n h^2 / 3)
  // = 2.1e-3 m/s; with the bias, the RMS error stays under 1e-2 m/s.
  CHECK(std::sqrt(sum_sq / static_cast<double>(q.size())) < 1e-2);
}

TEST_CASE("local polynomial fit widens its window across gaps", "[signal]") {
  // A line sampled at 90 Hz with a 1.5 s hole: inside the hole the window reaches the
  // nearest samples, and the fit is still exact.
  std::vector<double> t, x;
  for (double s : sampled(90.0, 0.0, 5.0)) {
    if (s > 2.0 && s < 3.5) continue;
    t.push_back(s);
    x.push_back(2.0 * s + 1.0);
  }
  const auto fit = local_polynomial_fit(t, x, std::vector<double>{2.2, 2.75, 3.4}, {0.25, 2});
  for (std::size_t i = 0; i < 3; ++i) CHECK(fit.rate[i] == Approx(2.0).margin(1e-9));
  CHECK(fit.value[1] == Approx(6.5).margin(1e-9));
  const std::vector<double> few_t{0.0, 1.0, 2.0}, few_x{0, 1, 2};
  CHECK_THROWS_AS(local_polynomial_fit(few_t, few_x, std::vector<double>{1.0}, {5.0, 2}),
                  std::invalid_argument);
}

TEST_CASE("mean and population standard deviation, summed in order", "[signal][statistics]") {
  const std::vector<double> x = {2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0};
  const MeanSd m = mean_and_sd(x);
  CHECK(m.mean == 5.0);
  CHECK(m.sd == 2.0);
  const std::vector<double> constant(5, 3.25);
  CHECK(mean_and_sd(constant).sd == 0.0);
  CHECK(mean_and_sd(constant).mean == 3.25);
}
