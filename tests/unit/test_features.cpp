#include <catch2/catch.hpp>
#include <cmath>

#include "features/features.hpp"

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
