#include "calibration/inverse.hpp"
#include "tests/calibration/quadratic_model.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace calibration;

using calibration_test::quadratic;

TEST_CASE("inverse: both roots of a 1-D quadratic", "[calibration][inverse]") {
  const auto m = quadratic(1, {0.0, 0.0, 1.0});  // y = x^2
  const auto r = inverse_solve(m, 0.25);
  REQUIRE(r.solutions.size() == 2);
  for (const auto& s : r.solutions) {
    CHECK(std::abs(m.predict(s.x) - 0.25) < 1e-8);
    CHECK(std::abs(std::abs(s.x(0)) - 0.5) < 1e-7);
  }
  CHECK(r.solutions[0].x(0) * r.solutions[1].x(0) < 0.0);  // one on each side
}

TEST_CASE("inverse: nearest point of a linear level set is unique", "[calibration][inverse]") {
  PolynomialModel m;
  m.factor_names = {"a", "b"};
  m.terms = model_terms(ModelKind::linear, 2);
  m.coefficients = Eigen::Vector3d(1.0, 2.0, 1.0);  // y = 1 + 2a + b
  const auto r = inverse_solve(m, 2.0);
  REQUIRE(r.solutions.size() == 1);
  // Closest point of 2a + b = 1 to the origin: (2, 1) / 5.
  CHECK(r.solutions[0].x(0) == Approx(0.4).margin(1e-7));
  CHECK(r.solutions[0].x(1) == Approx(0.2).margin(1e-7));
  CHECK(std::abs(r.solutions[0].residual) < 1e-8);
}

TEST_CASE("inverse: two local solutions of a 2-D quadratic", "[calibration][inverse]") {
  // y = a^2 + 0.1 b, target 0.25. On the level set b = 2.5 - 10 a^2 (|b| <= 1) the squared
  // distance a^2 + b^2 is minimal where 1 = 20 (2.5 - 10 a^2): a = +-sqrt(0.245), b = 0.05.
  const auto m = quadratic(2, {0.0, 0.0, 0.1, 0.0, 1.0, 0.0});
  REQUIRE(m.terms[4].name(m.factor_names) == "x1^2");
  const auto r = inverse_solve(m, 0.25);
  REQUIRE(r.solutions.size() == 2);
  for (const auto& s : r.solutions) {
    CHECK(std::abs(s.residual) < 1e-8);
    CHECK(std::abs(s.x(0)) == Approx(std::sqrt(0.245)).margin(1e-5));
    CHECK(s.x(1) == Approx(0.05).margin(1e-5));
  }
  CHECK(r.solutions[0].x(0) * r.solutions[1].x(0) < 0.0);
}

TEST_CASE("inverse: respects bounds and reports unreachable targets", "[calibration][inverse]") {
  const auto m = quadratic(1, {0.0, 0.0, 1.0});
  const auto r = inverse_solve(m, 5.0);
  CHECK_FALSE(r.reachable());
  CHECK(std::abs(r.closest.x(0)) == Approx(1.0).margin(1e-9));  // the box edge
  CHECK(r.closest.predicted == Approx(1.0).margin(1e-9));
  // Only the positive root lies in [0, 2].
  InverseOptions o;
  o.lower = Eigen::VectorXd::Constant(1, 0.0);
  o.upper = Eigen::VectorXd::Constant(1, 2.0);
  const auto r2 = inverse_solve(m, 2.0, o);
  REQUIRE(r2.solutions.size() == 1);
  CHECK(r2.solutions[0].x(0) == Approx(std::sqrt(2.0)).margin(1e-7));
  o.upper = Eigen::VectorXd::Constant(1, -1.0);
  CHECK_THROWS_AS(inverse_solve(m, 1.0, o), std::invalid_argument);
}

TEST_CASE("inverse: Halton points are in the unit cube and low-discrepancy", "[calibration][inverse]") {
  const Eigen::MatrixXd h = halton_points(64, 3);
  CHECK(h.minCoeff() > 0.0);
  CHECK(h.maxCoeff() < 1.0);
  CHECK(h(0, 0) == 0.5);
  CHECK(h(0, 1) == Approx(1.0 / 3.0));
  CHECK(h(1, 0) == 0.25);
  // Each half of [0,1) in every coordinate holds about half of the points.
  for (int j = 0; j < 3; ++j) CHECK(std::abs((h.col(j).array() < 0.5).count() - 32) <= 2);
}
