#include "calibration/coding.hpp"
#include "calibration/terms.hpp"

#include <catch2/catch.hpp>

using namespace calibration;

TEST_CASE("coding: natural and coded units round-trip", "[calibration][coding]") {
  const FactorCoding c{"X7", 8.4, 1.6};
  CHECK(c.to_coded(10.0) == Approx(1.0));
  CHECK(c.to_coded(6.8) == Approx(-1.0));
  CHECK(c.to_coded(8.4) == Approx(0.0).margin(1e-15));
  CHECK(c.to_natural(c.to_coded(9.981)) == Approx(9.981).epsilon(1e-14));
  const auto l = FactorCoding::from_levels("X3", 0.1, 0.2);
  CHECK(l.centre == Approx(0.15));
  CHECK(l.half_range == Approx(0.05));
  CHECK_THROWS_AS(FactorCoding::from_levels("X3", 0.2, 0.2), std::invalid_argument);
}

TEST_CASE("coding: parse NAME=centre:half_range lists", "[calibration][coding]") {
  const auto v = parse_coding_list("X3=0.18:0.02, X5=0.36:0.04,X7=8.4:1.6");
  REQUIRE(v.size() == 3);
  CHECK(v[0].name == "X3");
  CHECK(v[0].centre == 0.18);
  CHECK(v[0].half_range == 0.02);
  CHECK(v[2].name == "X7");
  CHECK(v[2].half_range == 1.6);
  CHECK(parse_coding_list("A=+1e8:5e7")[0].centre == 1e8);
  CHECK_THROWS_WITH(parse_coding_list("X3=0.18"), Catch::Contains("NAME=centre:half_range"));
  CHECK_THROWS_WITH(parse_coding_list("X3=a:1"), Catch::Contains("'a' is not a finite number"));
  CHECK_THROWS_WITH(parse_coding_list("X3=1:0"), Catch::Contains("half-range must be finite and > 0"));
  CHECK_THROWS_WITH(parse_coding_list("X3=1:-2"), Catch::Contains("half-range"));
  CHECK_THROWS_WITH(parse_coding_list("X3=1:nan"), Catch::Contains("not a finite number"));
  CHECK_THROWS_WITH(parse_coding_list("X3=1:1,X3=2:1"), Catch::Contains("given twice"));
  CHECK_THROWS_WITH(parse_coding_list("X3=1:1,,X5=2:1"), Catch::Contains("empty item"));
  CHECK_THROWS_WITH(parse_coding_list("=1:1"), Catch::Contains("empty name"));
}

TEST_CASE("terms: Design-Expert order and names", "[calibration][terms]") {
  const std::vector<std::string> names{"X3", "X5", "X7"};
  std::vector<std::string> got;
  for (const auto& t : model_terms(ModelKind::quadratic, 3)) got.push_back(t.name(names));
  const std::vector<std::string> want{"1",     "X3",    "X5",    "X7",   "X3*X5",
                                      "X3*X7", "X5*X7", "X3^2", "X5^2", "X7^2"};
  CHECK(got == want);
  CHECK(model_terms(ModelKind::linear, 4).size() == 5);
  CHECK(model_terms(ModelKind::interaction, 4).size() == 11);
  CHECK(model_terms(ModelKind::quadratic, 4).size() == 15);
  CHECK(parse_model_kind("interaction") == ModelKind::interaction);
  CHECK_THROWS_WITH(parse_model_kind("cubic"), Catch::Contains("unknown model 'cubic'"));
}

TEST_CASE("terms: polynomial value and gradient agree with finite differences",
          "[calibration][terms]") {
  PolynomialModel m;
  m.factor_names = {"A", "B", "C"};
  m.terms = model_terms(ModelKind::quadratic, 3);
  m.coefficients.resize(10);
  m.coefficients << 1.0, -2.0, 0.5, 3.0, 0.25, -1.5, 0.75, 2.0, -0.5, 1.25;
  Eigen::VectorXd x(3);
  x << 0.3, -0.7, 0.45;
  // Hand-expanded polynomial.
  const double a = x(0), b = x(1), c = x(2);
  const double y = 1 - 2 * a + 0.5 * b + 3 * c + 0.25 * a * b - 1.5 * a * c + 0.75 * b * c +
                   2 * a * a - 0.5 * b * b + 1.25 * c * c;
  CHECK(m.predict(x) == Approx(y).epsilon(1e-14));
  const Eigen::VectorXd g = m.gradient(x);
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    const double h = 1e-6;
    xp(j) += h;
    xm(j) -= h;
    CHECK(g(j) == Approx((m.predict(xp) - m.predict(xm)) / (2 * h)).epsilon(1e-8));
  }
  CHECK(m.coefficient("A*C") == -1.5);
  CHECK(m.coefficient("C^2") == 1.25);
  CHECK_THROWS_AS(m.coefficient("C*A"), std::out_of_range);
}
