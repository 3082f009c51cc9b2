#include "calibration/designs.hpp"
#include "calibration/regression.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace calibration;

TEST_CASE("regression: exact recovery of known quadratic coefficients", "[calibration][regression]") {
  const Eigen::MatrixXd d = central_composite(3, 4);
  const std::vector<std::string> names{"A", "B", "C"};
  PolynomialModel truth;
  truth.factor_names = names;
  truth.terms = model_terms(ModelKind::quadratic, 3);
  truth.coefficients.resize(10);
  truth.coefficients << 24.0, 1.5, -1.1, 0.25, 0.5, -0.15, 0.25, 0.4, -0.3, 0.5;
  Eigen::VectorXd y(d.rows());
  for (Eigen::Index i = 0; i < d.rows(); ++i) y(i) = truth.predict(d.row(i).transpose());
  const FitResult f = fit_polynomial(d, y, ModelKind::quadratic, names);
  CHECK((f.model.coefficients - truth.coefficients).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(f.r2 == Approx(1.0).epsilon(1e-12));
  CHECK(f.ss_residual < 1e-20);
  CHECK(f.df_model == 9);
  CHECK(f.df_residual == static_cast<int>(d.rows()) - 10);
}

TEST_CASE("regression: straight line against the textbook formulas", "[calibration][regression]") {
  Eigen::MatrixXd x(7, 1);
  x << -1.0, -0.5, 0.0, 0.25, 0.5, 0.75, 1.0;
  Eigen::VectorXd y(7);
  y << 1.9, 3.2, 3.9, 4.6, 5.2, 5.4, 6.3;
  const FitResult f = fit_polynomial(x, y, ModelKind::linear, {"x"});
  // Closed form: b1 = Sxy / Sxx, b0 = ybar - b1 xbar, se(b1) = sqrt(MSE / Sxx),
  // se(b0) = sqrt(MSE (1/n + xbar^2 / Sxx)).
  const double n = 7, xbar = x.mean(), ybar = y.mean();
  const double sxx = (x.col(0).array() - xbar).square().sum();
  const double sxy = ((x.col(0).array() - xbar) * (y.array() - ybar)).sum();
  const double b1 = sxy / sxx, b0 = ybar - b1 * xbar;
  const double sse = (y.array() - b0 - b1 * x.col(0).array()).square().sum();
  const double mse = sse / (n - 2), sst = (y.array() - ybar).square().sum();
  CHECK(f.model.coefficient("x") == Approx(b1).epsilon(1e-13));
  CHECK(f.model.coefficient("1") == Approx(b0).epsilon(1e-13));
  CHECK(f.term("x").std_error == Approx(std::sqrt(mse / sxx)).epsilon(1e-12));
  CHECK(f.term("1").std_error == Approx(std::sqrt(mse * (1 / n + xbar * xbar / sxx))).epsilon(1e-12));
  CHECK(f.term("x").t == Approx(b1 / std::sqrt(mse / sxx)).epsilon(1e-12));
  CHECK(f.term("x").F == Approx(f.term("x").t * f.term("x").t).epsilon(1e-12));
  CHECK(f.r2 == Approx(1.0 - sse / sst).epsilon(1e-12));
  CHECK(f.adj_r2 == Approx(1.0 - (sse / (n - 2)) / (sst / (n - 1))).epsilon(1e-12));
  CHECK(f.model_F == Approx((sst - sse) / mse).epsilon(1e-12));
  // With one regressor the model F test and the slope t test are the same test.
  CHECK(f.model_p == Approx(f.term("x").p).epsilon(1e-10));
  CHECK_FALSE(f.lack_of_fit.has_value());  // no replicates

  // PRESS from the hat matrix equals brute-force leave-one-out refits.
  double press = 0.0;
  for (int i = 0; i < 7; ++i) {
    Eigen::MatrixXd xl(6, 1);
    Eigen::VectorXd yl(6);
    for (int r = 0, w = 0; r < 7; ++r)
      if (r != i) {
        xl(w, 0) = x(r, 0);
        yl(w++) = y(r);
      }
    const FitResult g = fit_polynomial(xl, yl, ModelKind::linear, {"x"});
    Eigen::VectorXd xi(1);
    xi << x(i, 0);
    press += std::pow(y(i) - g.model.predict(xi), 2);
  }
  CHECK(f.press == Approx(press).epsilon(1e-11));
  CHECK(f.pred_r2 == Approx(1.0 - press / sst).epsilon(1e-11));
}

TEST_CASE("regression: p values match printed t and F table quantiles", "[calibration][regression]") {
  // t(0.025; 4) = 2.776445, t(0.005; 9) = 3.249836, F(0.05; 4, 4) = 6.388233,
  // F(0.01; 9, 9) = 5.351129 (standard tables).
  CHECK(t_two_sided_p(2.776445, 4) == Approx(0.05).epsilon(1e-5));
  CHECK(t_two_sided_p(-3.249836, 9) == Approx(0.01).epsilon(1e-5));
  CHECK(f_upper_p(6.388233, 4, 4) == Approx(0.05).epsilon(1e-5));
  CHECK(f_upper_p(5.351129, 9, 9) == Approx(0.01).epsilon(1e-5));
  CHECK(std::isnan(t_two_sided_p(1.0, 0)));
}

TEST_CASE("regression: lack of fit against pure error from replicates", "[calibration][regression]") {
  // A straight line fitted to curved data with replicated settings.
  Eigen::MatrixXd x(9, 1);
  x << -1, -1, 0, 0, 0, 1, 1, 0.5, -0.5;
  Eigen::VectorXd y(9);
  y << 1.0, 1.2, 0.1, -0.1, 0.05, 1.1, 0.9, 0.3, 0.2;
  const FitResult f = fit_polynomial(x, y, ModelKind::linear, {"x"});
  REQUIRE(f.lack_of_fit.has_value());
  // Pure error by hand: groups {1.0,1.2}, {0.1,-0.1,0.05}, {1.1,0.9}.
  const double m0 = (0.1 - 0.1 + 0.05) / 3.0;
  const double ss_pe = 2 * 0.01 + (std::pow(0.1 - m0, 2) + std::pow(-0.1 - m0, 2) +
                                   std::pow(0.05 - m0, 2)) +
                       2 * 0.01;
  const auto& l = *f.lack_of_fit;
  CHECK(l.df_pure_error == 4);
  CHECK(l.df_lack_of_fit == 3);  // 7 residual df - 4
  CHECK(l.ss_pure_error == Approx(ss_pe).epsilon(1e-12));
  CHECK(l.ss_lack_of_fit == Approx(f.ss_residual - ss_pe).epsilon(1e-12));
  CHECK(l.F == Approx((l.ss_lack_of_fit / 3) / (ss_pe / 4)).epsilon(1e-12));
  CHECK(l.p < 0.01);  // the curvature is not noise
  // The quadratic model removes the lack of fit.
  const FitResult q = fit_polynomial(x, y, ModelKind::quadratic, {"x"});
  REQUIRE(q.lack_of_fit.has_value());
  CHECK(q.lack_of_fit->p > 0.05);
  CHECK(q.lack_of_fit->ss_pure_error == Approx(ss_pe).epsilon(1e-12));
}

TEST_CASE("regression: refuses designs that cannot estimate the model", "[calibration][regression]") {
  const Eigen::MatrixXd ff = full_factorial(3);
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(8, 0.0, 1.0);
  // Squares of +-1 columns equal the intercept column: rank deficient.
  CHECK_THROWS_WITH(fit_polynomial(ff, y, ModelKind::quadratic, {"A", "B", "C"}),
                    Catch::Contains("cannot estimate"));
  CHECK_THROWS_WITH(fit_polynomial(ff.topRows(3), y.head(3), ModelKind::linear, {"A", "B", "C"}),
                    Catch::Contains("3 runs cannot estimate 4 terms"));
  Eigen::VectorXd bad = y;
  bad(2) = NAN;
  CHECK_THROWS_WITH(fit_polynomial(ff, bad, ModelKind::linear, {"A", "B", "C"}),
                    Catch::Contains("non-finite"));
  // A saturated but estimable model: no residual df, statistics are NaN rather than made up.
  const FitResult s = fit_polynomial(ff, y, ModelKind::interaction, {"A", "B", "C"});
  CHECK(s.df_residual == 1);
  const FitResult sat = fit_polynomial(ff.leftCols(2).topRows(4), y.head(4), ModelKind::interaction,
                                       {"A", "B"});
  CHECK(sat.df_residual == 0);
  CHECK(std::isnan(sat.model_p));
  CHECK(std::isnan(sat.term("A").p));
}
