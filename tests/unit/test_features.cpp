#include <catch2/catch.hpp>
#include <cmath>

#include "features/features.hpp"
#include "features/response.hpp"

using namespace saferoute::features;

TEST_CASE("features of a robot relative to the head", "[features]") {
  // Robot 3 m ahead, 4 m left, 0.4 m above the head, flying away at 2 m/s along x.
  const auto x = compute_features<double>({3.0, 4.0, 1.6}, {2.0, 0.0, 0.0}, {0.0, 0.0, 1.2});
  const double d = std::sqrt(9.0 + 16.0 + 0.16);
  CHECK(x[kD] == Approx(d));
  CHECK(x[kDdot] == Approx(3.0 * 2.0 / d));
  CHECK(x[kX] == Approx(3.0));
  CHECK(x[kY] == Approx(4.0));
  CHECK(x[kZ] == Approx(0.4));
  CHECK(x[kVx] == Approx(2.0));
  CHECK(kFeatureNames[kDdot] == "ddot_mps");
}

TEST_CASE("a moving head changes the relative velocity", "[features]") {
  const auto x =
      compute_features<double>({5.0, 0.0, 1.2}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.2}, {0.0, 1.0, 0.0});
  CHECK(x[kVy] == Approx(0.0));
  CHECK(x[kDdot] == Approx(0.0));
}

TEST_CASE("distance rate is zero where the direction is undefined", "[features]") {
  const auto x = compute_features<double>({0.0, 0.0, 1.2}, {1.0, 0.0, 0.0}, {0.0, 0.0, 1.2});
  CHECK(x[kD] == 0.0);
  CHECK(x[kDdot] == 0.0);
}

TEST_CASE("the simulator's response: softplus limits and exact derivatives", "[features]") {
  using saferoute::features::ResponseShape;
  using saferoute::features::robot_response;
  using saferoute::features::softplus;
  // The softplus is a smooth max(0, u): above it by w log 2 at most (at 0), by under
  // 1e-8 w beyond 20 widths; w = 0 is the hinge.
  for (double w : {0.05, 0.25, 1.0}) {
    CHECK(softplus(0.0, w).value == Approx(w * std::log(2.0)).epsilon(1e-14));
    CHECK(softplus(20.0 * w, w).value - 20.0 * w < 1e-8 * w);
    CHECK(softplus(-20.0 * w, w).value < 1e-8 * w);
    CHECK(softplus(-1e6, w).value == 0.0);  // no overflow far out
    CHECK(softplus(1e6, w).value == 1e6);
  }
  CHECK(softplus(-0.3, 0.0).value == 0.0);
  CHECK(softplus(0.3, 0.0).value == 0.3);
  // The response itself: the form the simulator documents, and its partial
  // derivatives against central differences.
  const ResponseShape shape{8.0, 0.6, 4.0, 0.25};
  CHECK(robot_response(3.0, -4.0, ResponseShape{8.0, 0.6, 4.0, 0.0}).value ==
        Approx(std::exp(-3.0 / 8.0) * 1.6).epsilon(1e-14));
  const double h = 1e-5;
  for (double d : {1.0, 5.0, 30.0}) {
    for (double rate : {-5.0, -0.3, 0.0, 0.2, 4.0}) {
      const auto r = robot_response(d, rate, shape);
      const auto d_up = robot_response(d + h, rate, shape),
                 d_down = robot_response(d - h, rate, shape);
      const auto r_up = robot_response(d, rate + h, shape),
                 r_down = robot_response(d, rate - h, shape);
      const double scale = r.value;
      CHECK(r.d ==
            Approx((d_up.value - d_down.value) / (2 * h)).epsilon(1e-7).margin(1e-9 * scale));
      CHECK(r.ddot ==
            Approx((r_up.value - r_down.value) / (2 * h)).epsilon(1e-7).margin(1e-9 * scale));
      CHECK(r.d_d == Approx((d_up.d - d_down.d) / (2 * h)).epsilon(1e-6).margin(1e-8 * scale));
      CHECK(r.d_ddot == Approx((r_up.d - r_down.d) / (2 * h)).epsilon(1e-6).margin(1e-8 * scale));
      CHECK(r.ddot_ddot ==
            Approx((r_up.ddot - r_down.ddot) / (2 * h)).epsilon(1e-6).margin(1e-8 * scale));
    }
  }
}
