#include "calibration/envelope_solve.hpp"
#include "tests/calibration/quadratic_model.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace calibration;

using calibration_test::quadratic;

TEST_CASE("envelope solve: two responses, two factors, a reachable target is hit exactly", "[calibration][envelope]") {
  // y1 = 10 + 2 x1 + x2 + 0.5 x1^2, y2 = 20 - x1 + 3 x2 + 0.2 x1 x2; targets from x* = (0.3, -0.4)
  const auto m1 = quadratic(2, {10, 2, 1, 0, 0.5, 0});
  const auto m2 = quadratic(2, {20, -1, 3, 0.2, 0, 0});
  Eigen::VectorXd xs(2);
  xs << 0.3, -0.4;
  const auto s = envelope_solve({m1, m2}, {m1.predict(xs), m2.predict(xs)});
  CHECK(std::abs(s.x(0) - 0.3) < 1e-6);
  CHECK(std::abs(s.x(1) + 0.4) < 1e-6);
  CHECK(s.objective < 1e-14);
  CHECK(s.worst_relative_miss < 1e-7);
  CHECK_FALSE(s.on_boundary);
}

TEST_CASE("envelope solve: more responses than factors gives the weighted least-squares point", "[calibration][envelope]") {
  // one factor, three straight lines y_m = a_m + b_m x, targets t_m; with w_m = 1 / t_m^2 the
  // minimiser of sum w (a + b x - t)^2 is x = sum w b (t - a) / sum w b^2
  const double a[3] = {10, 20, 40}, b[3] = {1, 2, 4}, t[3] = {10.5, 21.2, 41.6};
  std::vector<PolynomialModel> ms;
  double num = 0, den = 0;
  for (int m = 0; m < 3; ++m) {
    ms.push_back(quadratic(1, {a[m], b[m], 0}));
    const double w = 1 / (t[m] * t[m]);
    num += w * b[m] * (t[m] - a[m]);
    den += w * b[m] * b[m];
  }
  const double x_ls = num / den;
  REQUIRE(std::abs(x_ls) < 1);
  const auto s = envelope_solve(ms, {t[0], t[1], t[2]});
  CHECK(std::abs(s.x(0) - x_ls) < 1e-7);
  double S = 0;
  for (int m = 0; m < 3; ++m) S += std::pow((a[m] + b[m] * x_ls - t[m]) / t[m], 2);
  CHECK(s.objective == Approx(S).epsilon(1e-6));
  CHECK(s.objective > 1e-6);   // the three cannot all be met
  // explicit weights: all on the first line, which it then meets exactly
  EnvelopeOptions o;
  o.weights = {1, 0, 0};
  const auto s1 = envelope_solve(ms, {t[0], t[1], t[2]}, o);
  CHECK(std::abs(s1.x(0) - 0.5) < 1e-6);
  CHECK(std::abs(s1.relative_miss[0]) < 1e-8);
}

TEST_CASE("envelope solve: a target outside the box ends on its boundary and says so", "[calibration][envelope]") {
  const auto m1 = quadratic(2, {10, 1, 0, 0, 0, 0});   // y1 = 10 + x1: 12 needs x1 = 2
  const auto m2 = quadratic(2, {10, 0, 1, 0, 0, 0});   // y2 = 10 + x2: 10.5 at x2 = 0.5
  const auto s = envelope_solve({m1, m2}, {12, 10.5});
  CHECK(s.on_boundary);
  CHECK(std::abs(s.x(0) - 1) < 1e-9);
  CHECK(std::abs(s.x(1) - 0.5) < 1e-6);
  CHECK(s.worst_relative_miss == Approx(1.0 / 12).epsilon(1e-6));
}

TEST_CASE("envelope solve: a flat valley is left at the point nearest the anchor", "[calibration][envelope]") {
  // y = x1 + x2 = 0.4 is met on a whole line; nearest the centre is (0.2, 0.2), nearest (1, 0) is (0.7, -0.3)
  const auto m = quadratic(2, {0, 1, 1, 0, 0, 0});
  const auto s = envelope_solve({m}, {0.4});
  CHECK(std::abs(s.x(0) - 0.2) < 1e-4);
  CHECK(std::abs(s.x(1) - 0.2) < 1e-4);
  EnvelopeOptions o;
  o.anchor = Eigen::Vector2d(1, 0);
  const auto s2 = envelope_solve({m}, {0.4}, o);
  CHECK(std::abs(s2.x(0) - 0.7) < 1e-4);
  CHECK(std::abs(s2.x(1) + 0.3) < 1e-4);
}

TEST_CASE("envelope solve: inconsistent input is refused", "[calibration][envelope]") {
  const auto m1 = quadratic(1, {1, 1, 0});
  const auto m2 = quadratic(2, {1, 1, 0, 0, 0, 0});
  CHECK_THROWS_AS(envelope_solve({}, {}), std::invalid_argument);
  CHECK_THROWS_AS(envelope_solve({m1, m2}, {1, 1}), std::invalid_argument);
  CHECK_THROWS_AS(envelope_solve({m1}, {1, 2}), std::invalid_argument);
  CHECK_THROWS_AS(envelope_solve({m1}, {0.0}), std::invalid_argument);
  CHECK_THROWS_AS(envelope_solve({m1}, {NAN}), std::invalid_argument);
  EnvelopeOptions o;
  o.weights = {1, 1};
  CHECK_THROWS_AS(envelope_solve({m1}, {1}, o), std::invalid_argument);
}
