#include "calibration/designs.hpp"
#include "calibration/terms.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <cmath>

using namespace calibration;

namespace {

bool is_pm1(const Eigen::MatrixXd& d) {
  return ((d.array() == 1.0) || (d.array() == -1.0)).all();
}

// Scaled prediction variance x' (X'X)^-1 x of the full quadratic model at coded point x.
double prediction_variance(const Eigen::MatrixXd& design, const Eigen::VectorXd& x) {
  const int k = static_cast<int>(design.cols());
  const auto terms = model_terms(ModelKind::quadratic, k);
  const Eigen::MatrixXd X = model_matrix(terms, design);
  const Eigen::MatrixXd inv = (X.transpose() * X).inverse();
  const Eigen::MatrixXd f = model_matrix(terms, x.transpose());
  return (f * inv * f.transpose())(0, 0);
}

}  // namespace

TEST_CASE("designs: Plackett-Burman designs are orthogonal and balanced", "[calibration][designs]") {
  for (int n : {12, 20, 24}) {
    const Eigen::MatrixXd d = plackett_burman(n);
    INFO("N = " << n);
    REQUIRE(d.rows() == n);
    REQUIRE(d.cols() == n - 1);
    CHECK(is_pm1(d));
    CHECK((d.colwise().sum().array() == 0.0).all());
    const Eigen::MatrixXd g = d.transpose() * d;
    CHECK((g - n * Eigen::MatrixXd::Identity(n - 1, n - 1)).cwiseAbs().maxCoeff() == 0.0);
    CHECK((d.row(n - 1).array() == -1.0).all());
  }
  CHECK_THROWS_AS(plackett_burman(16), std::invalid_argument);
}

TEST_CASE("designs: PB12 generator row and cyclic shift", "[calibration][designs]") {
  const Eigen::MatrixXd d = plackett_burman(12);
  const double gen[11] = {1, 1, -1, 1, 1, 1, -1, -1, -1, 1, -1};
  for (int j = 0; j < 11; ++j) CHECK(d(0, j) == gen[j]);
  for (int i = 1; i < 11; ++i)
    for (int j = 0; j < 11; ++j) CHECK(d(i, j) == d(i - 1, (j + 10) % 11));
}

TEST_CASE("designs: full factorial", "[calibration][designs]") {
  for (int k = 1; k <= 6; ++k) {
    const Eigen::MatrixXd d = full_factorial(k);
    const int n = 1 << k;
    REQUIRE(d.rows() == n);
    REQUIRE(d.cols() == k);
    CHECK(is_pm1(d));
    CHECK((d.transpose() * d - n * Eigen::MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff() == 0.0);
    // All runs distinct.
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) CHECK((d.row(a) - d.row(b)).cwiseAbs().sum() > 0.0);
  }
  const Eigen::MatrixXd d3 = full_factorial(3);
  CHECK(d3(0, 0) == -1);
  CHECK(d3(1, 0) == 1);  // factor 0 alternates fastest (standard order)
  CHECK(d3(1, 1) == -1);
  CHECK(d3(2, 1) == 1);
  CHECK(d3(4, 2) == 1);
}

TEST_CASE("designs: central composite run count and rotatability", "[calibration][designs]") {
  CHECK(rotatable_alpha(2) == Approx(std::sqrt(2.0)));
  CHECK(rotatable_alpha(3) == Approx(1.681793).epsilon(1e-6));
  CHECK(rotatable_alpha(4) == Approx(2.0));
  for (int k = 2; k <= 5; ++k) {
    const int nc = k + 2;
    const Eigen::MatrixXd d = central_composite(k, nc);
    INFO("k = " << k);
    REQUIRE(d.rows() == (1 << k) + 2 * k + nc);
    // Moment conditions of rotatability: sum x_i^4 = 3 sum x_i^2 x_j^2, odd moments zero.
    const Eigen::ArrayXXd a = d.array();
    for (int i = 0; i < k; ++i) {
      CHECK(std::abs(a.col(i).sum()) < 1e-12);
      CHECK(std::abs(a.col(i).pow(3).sum()) < 1e-12);
      for (int j = 0; j < k; ++j) {
        if (i == j) continue;
        CHECK((a.col(i).pow(4)).sum() ==
              Approx(3.0 * (a.col(i).square() * a.col(j).square()).sum()).epsilon(1e-12));
        CHECK(std::abs((a.col(i) * a.col(j)).sum()) < 1e-12);
      }
    }
    // Prediction variance is constant on spheres about the centre.
    for (double r : {0.5, 1.0, 1.5}) {
      std::vector<double> v;
      for (int dir = 0; dir < 8; ++dir) {
        Eigen::VectorXd u(k);
        for (int j = 0; j < k; ++j) u(j) = std::sin(1.7 * dir + 0.9 * j + 0.3) + 0.1 * j;
        v.push_back(prediction_variance(d, r * u.normalized()));
      }
      for (double x : v) CHECK(x == Approx(v[0]).epsilon(1e-9));
    }
  }
  // A face-centred design (alpha = 1) is not rotatable: the variance changes with direction.
  const Eigen::MatrixXd fc = central_composite(3, 5, 1.0);
  Eigen::VectorXd e1 = Eigen::VectorXd::Zero(3), diag = Eigen::VectorXd::Ones(3).normalized();
  e1(0) = 1.0;
  CHECK(std::abs(prediction_variance(fc, e1) - prediction_variance(fc, diag)) > 1e-3);
}

TEST_CASE("designs: Box-Behnken run counts and structure", "[calibration][designs]") {
  CHECK(box_behnken(3, 3).rows() == 15);
  CHECK(box_behnken(4, 5).rows() == 29);
  CHECK(box_behnken(5, 6).rows() == 46);
  const Eigen::MatrixXd d = box_behnken(4, 5);
  for (Eigen::Index r = 0; r < 24; ++r) {
    CHECK((d.row(r).array() != 0.0).count() == 2);
    CHECK(d.row(r).cwiseAbs().sum() == 2.0);
  }
  CHECK(d.bottomRows(5).cwiseAbs().sum() == 0.0);
  // Balanced, first-order orthogonal, and it can estimate the full quadratic model.
  CHECK(d.colwise().sum().cwiseAbs().maxCoeff() == 0.0);
  const Eigen::MatrixXd g = d.transpose() * d;
  CHECK((g - g.diagonal().asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff() == 0.0);
  const Eigen::MatrixXd X = model_matrix(model_terms(ModelKind::quadratic, 4), d);
  CHECK(Eigen::FullPivLU<Eigen::MatrixXd>(X).rank() == 15);
  CHECK_THROWS_AS(box_behnken(2, 1), std::invalid_argument);
}

TEST_CASE("designs: path of steepest ascent follows the gradient", "[calibration][designs]") {
  Eigen::VectorXd g(3), o = Eigen::VectorXd::Zero(3);
  g << 2.0, -1.0, 0.5;
  const Eigen::MatrixXd p = steepest_ascent_path(g, o, 0, 0.4, 5);
  REQUIRE(p.rows() == 6);
  for (int s = 1; s <= 5; ++s) {
    const Eigen::VectorXd step = (p.row(s) - p.row(s - 1)).transpose();
    CHECK(step(0) == Approx(0.4));
    CHECK(step.normalized().dot(g.normalized()) == Approx(1.0).epsilon(1e-14));
  }
  const Eigen::MatrixXd q = steepest_ascent_path(g, o, 1, 0.1, 2, /*ascent=*/false);
  CHECK(q(1, 1) == Approx(0.1));  // descent: factor 1 goes up since its gradient is negative
  CHECK(q(1, 0) == Approx(-0.2));
  g(2) = 0.0;
  CHECK_THROWS_AS(steepest_ascent_path(g, o, 2, 0.1, 2), std::invalid_argument);
}
