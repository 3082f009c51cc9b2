// Reproduces the statistics of Hao et al. (Agronomy 2025, 15, 1421), Sections 3.1 and 3.2, from
// the tables transcribed in cases/paper/.
#include "calibration/coding.hpp"
#include "calibration/csv.hpp"
#include "calibration/designs.hpp"
#include "calibration/inverse.hpp"
#include "calibration/regression.hpp"
#include "calibration/screening.hpp"
#include "printed.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

using namespace calibration;
using calib_test::paper_file;
using calib_test::rounds_to;

namespace {

const std::vector<std::string> kPbCols{"X1", "X2", "X3", "X4",  "X5", "X6",
                                       "X7", "X8", "X9", "X10", "X11"};
const std::vector<std::string> kAor{"X3", "X5", "X7"};
const std::vector<std::string> kShear{"X12", "X13", "X14", "X15"};
const std::vector<FactorCoding> kCcdCoding{{"X3", 0.18, 0.02}, {"X5", 0.36, 0.04}, {"X7", 8.4, 1.6}};

ScreeningResult pb_screen() {
  const auto t = read_numeric_csv(paper_file("table3_pb_aor.csv"));
  return screen_two_level(t.numeric_columns(kPbCols), t.numeric_column("theta_deg"), kPbCols,
                          {"X8", "X9", "X10", "X11"});
}

FitResult ccd_fit() {
  const auto t = read_numeric_csv(paper_file("table5_ccd_aor.csv"));
  Eigen::MatrixXd x = t.numeric_columns(kAor);
  for (int j = 0; j < 3; ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, j) = kCcdCoding[j].to_coded(x(i, j));
  return fit_polynomial(x, t.numeric_column("theta_deg"), ModelKind::quadratic, kAor);
}

FitResult bbd_fit() {
  const auto t = read_numeric_csv(paper_file("table6_bbd_shear.csv"));
  return fit_polynomial(t.numeric_columns(kShear), t.numeric_column("M_kPa"), ModelKind::quadratic,
                        kShear);
}

// Table 2 natural levels -> coded, from the level table itself.
std::vector<FactorCoding> level_coding(const std::string& file) {
  const auto t = read_csv(paper_file(file));
  std::vector<FactorCoding> c;
  for (std::size_t r = 0; r < t.rows(); ++r)
    c.push_back(FactorCoding::from_levels(t.text(r, t.column_index("factor")),
                                          t.number(r, t.column_index("low")),
                                          t.number(r, t.column_index("high"))));
  return c;
}

}  // namespace

TEST_CASE("paper Table 3: the PB12 generator reproduces the printed sign matrix",
          "[calibration][paper]") {
  const auto t = read_numeric_csv(paper_file("table3_pb_aor.csv"));
  const Eigen::MatrixXd printed = t.numeric_columns(kPbCols);
  CHECK(printed == plackett_burman(12));
}

TEST_CASE("paper Section 3.1: Plackett-Burman screen finds X3, X5, X7", "[calibration][paper]") {
  const auto s = pb_screen();
  REQUIRE(s.df == 4);
  CHECK(rounds_to(s.factor("X3").effect, "7.205"));
  CHECK(rounds_to(s.factor("X5").effect, "7.665"));
  CHECK(rounds_to(s.factor("X7").effect, "2.042"));
  std::vector<std::string> sig;
  for (const auto& f : s.factors)
    if (f.significant) sig.push_back(f.name);
  CHECK(sig == std::vector<std::string>{"X3", "X5", "X7"});
  CHECK(s.factors.size() == 7);
  CHECK(s.dummies.size() == 4);
  // Ranking of Figure 6: X5 > X3 > X7 by |t|.
  CHECK(s.factor("X5").t > s.factor("X3").t);
  CHECK(s.factor("X3").t > s.factor("X7").t);
  for (const auto& f : s.factors)
    if (!f.significant) CHECK(std::abs(f.t) < std::abs(s.factor("X7").t));
}

TEST_CASE("paper Table 4: path of steepest ascent", "[calibration][paper]") {
  const auto t4 = read_numeric_csv(paper_file("table4_steepest_ascent.csv"));
  // Transcription check: each row's three printed errors imply one simulated angle.
  const double theta[3] = {28.34, 26.85, 24.56};
  const char* cols[3] = {"err_theta1_pct", "err_theta2_pct", "err_theta3_pct"};
  for (std::size_t r = 0; r < t4.rows(); ++r) {
    bool found = false;
    for (double s0 : {-1.0, 1.0}) {
      const double a0 = theta[0] * (1 + s0 * t4.number(r, t4.column_index(cols[0])) / 100);
      bool all = true;
      for (int c = 1; c < 3; ++c) {
        const double e = t4.number(r, t4.column_index(cols[c])) / 100;
        const double a = std::abs(theta[c] * (1 - e) - a0) < std::abs(theta[c] * (1 + e) - a0)
                             ? theta[c] * (1 - e)
                             : theta[c] * (1 + e);
        all = all && std::abs(a - a0) < 0.01;
      }
      found = found || all;
    }
    INFO("Table 4 row " << r + 1);
    CHECK(found);
  }

  // Our path from the PB first-order model: origin at the Table 1 low levels, X3 stepping by
  // 0.02 (Table 4's step), other factors along the gradient in coded units.
  const auto s = pb_screen();
  const auto levels = level_coding("table1_pb_levels.csv");
  std::map<std::string, FactorCoding> lv;
  for (const auto& c : levels) lv[c.name] = c;
  Eigen::Vector3d g(s.factor("X3").coefficient, s.factor("X5").coefficient,
                    s.factor("X7").coefficient);
  const Eigen::MatrixXd path = steepest_ascent_path(g, -Eigen::Vector3d::Ones(), 0,
                                                    0.02 / lv["X3"].half_range, 5);
  const Eigen::VectorXd x3 = t4.numeric_column("X3"), x5 = t4.numeric_column("X5"),
                        x7 = t4.numeric_column("X7");
  for (int r = 0; r < 6; ++r) {
    CHECK(lv["X3"].to_natural(path(r, 0)) == Approx(x3(r)).margin(1e-12));
    // Table 4 moves every factor by the same coded step (0.4 per row), i.e. along (1,1,1) from
    // the low corner to the high corner, not along the gradient (which would give X5 steps of
    // 0.0426 and X7 steps of 0.453).
    CHECK(lv["X5"].to_coded(x5(r)) == Approx(lv["X3"].to_coded(x3(r))).margin(1e-12));
    CHECK(lv["X7"].to_coded(x7(r)) == Approx(lv["X3"].to_coded(x3(r))).margin(1e-12));
  }
  const Eigen::Vector3d step = (path.row(1) - path.row(0)).transpose();
  CHECK(step.normalized().dot(g.normalized()) == Approx(1.0).epsilon(1e-14));
  CHECK(std::acos(g.normalized().dot(Eigen::Vector3d::Ones().normalized())) > 0.3);  // ~25 deg
  // The printed range X3 0.16-0.2, X5 0.32-0.4, X7 6.8-10 is rows 4-6 of Table 4.
  CHECK(x3(3) == 0.16);
  CHECK(x7(5) == 10.0);
}

TEST_CASE("paper Table 5: the rotatable CCD generator reproduces the design", "[calibration][paper]") {
  const auto t = read_numeric_csv(paper_file("table5_ccd_aor.csv"));
  const Eigen::MatrixXd d = central_composite(3, 5);
  REQUIRE(d.rows() == static_cast<Eigen::Index>(t.rows()));
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    for (int j = 0; j < 3; ++j) {
      const double printed = t.number(static_cast<std::size_t>(i), t.column_index(kAor[j]));
      // Axial values are printed to 6 significant digits.
      CHECK(kCcdCoding[j].to_natural(d(i, j)) == Approx(printed).epsilon(6e-6));
    }
}

TEST_CASE("paper Eq. (12): CCD fit of the angle of repose", "[calibration][paper]") {
  const auto f = ccd_fit();
  const std::vector<std::pair<std::string, std::string>> eq12{
      {"1", "24.02"},        {"X3", "1.47"},     {"X5", "1.12"},      {"X7", "0.2562"},
      {"X3*X5", "0.4875"},   {"X3*X7", "-0.1425"}, {"X5*X7", "0.25"}, {"X3^2", "0.3853"},
      {"X5^2", "0.2881"},    {"X7^2", "0.4843"}};
  for (const auto& [term, printed] : eq12) {
    INFO(term << ": fitted " << f.model.coefficient(term) << ", paper " << printed);
    CHECK(rounds_to(f.model.coefficient(term), printed));
  }
  CHECK(f.n == 19);
  REQUIRE(f.lack_of_fit.has_value());
  CHECK(f.lack_of_fit->df_pure_error == 4);
  CHECK(f.lack_of_fit->df_lack_of_fit == 5);
  CHECK(f.model_p < 0.001);
  CHECK(f.lack_of_fit->p > 0.05);
}

TEST_CASE("paper Table 6: Box-Behnken generator gives the printed runs", "[calibration][paper]") {
  const auto t = read_numeric_csv(paper_file("table6_bbd_shear.csv"));
  const Eigen::MatrixXd printed = t.numeric_columns(kShear);
  const Eigen::MatrixXd d = box_behnken(4, 5);
  REQUIRE(d.rows() == printed.rows());
  auto rows = [](const Eigen::MatrixXd& m) {
    std::vector<std::vector<double>> v;
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      std::vector<double> row;
      for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
      v.push_back(row);
    }
    std::sort(v.begin(), v.end());
    return v;
  };
  CHECK(rows(d) == rows(printed));  // same runs, the paper's run order differs
}

TEST_CASE("paper Eq. (13): Box-Behnken fit of the shear strength", "[calibration][paper]") {
  const auto f = bbd_fit();
  // Twelve of the fifteen printed coefficients reproduce to the printed digits.
  const std::vector<std::pair<std::string, std::string>> eq13{
      {"1", "65.37"},       {"X12", "2.62"},       {"X13", "1.04"},      {"X14", "-2.27"},
      {"X15", "0.537"},     {"X12*X13", "0.408"},  {"X12*X14", "-0.783"}, {"X12*X15", "0.16"},
      {"X13*X14", "2.41"},  {"X13*X15", "-1.36"},  {"X14*X15", "-1.08"},  {"X14^2", "1.99"}};
  for (const auto& [term, printed] : eq13) {
    INFO(term << ": fitted " << f.model.coefficient(term) << ", paper " << printed);
    CHECK(rounds_to(f.model.coefficient(term), printed));
  }
  // Three pure-quadratic coefficients do not reproduce from Table 6 as printed: least squares
  // gives X12^2 = 0.70533, X13^2 = -0.00467, X15^2 = 0.13533 where Eq. (13) prints 0.706,
  // -0.004, 0.137 (no single-value change of Table 6 reconciles all fifteen). The differences
  // are below 0.002 kPa; this records them rather than hides them.
  const std::vector<std::pair<std::string, std::string>> off{
      {"X12^2", "0.706"}, {"X13^2", "-0.004"}, {"X15^2", "0.137"}};
  for (const auto& [term, paper] : off) {
    INFO(term << ": fitted " << f.model.coefficient(term) << ", paper " << paper);
    CHECK_FALSE(rounds_to(f.model.coefficient(term), paper));
    CHECK(std::abs(f.model.coefficient(term) - std::stod(paper)) < 0.002);
  }
  // "R2 = 0.9041", "p < 0.0001", "lack of fit p > 0.05" (Section 3.2). We get R2 = 0.90422.
  CHECK(rounds_to(f.r2, "0.904"));
  CHECK(std::abs(f.r2 - 0.9041) < 2e-4);
  CHECK(f.model_p < 1e-4);
  REQUIRE(f.lack_of_fit.has_value());
  CHECK(f.lack_of_fit->p > 0.05);
  CHECK(f.lack_of_fit->df_pure_error == 4);
  // Significance as stated: X12, X14 extremely significant, X13 significant, X15 not.
  CHECK(f.term("X12").p < 0.01);
  CHECK(f.term("X14").p < 0.01);
  CHECK(f.term("X13").p < 0.05);
  CHECK(f.term("X13").p > 0.01);
  CHECK(f.term("X15").p > 0.05);
}

TEST_CASE("paper Table 7: calibrated parameters lie on the fitted target levels",
          "[calibration][paper]") {
  const auto t7 = read_csv(paper_file("table7_parameters.csv"));
  auto value = [&](const std::string& param, const std::string& layer) {
    for (std::size_t r = 0; r < t7.rows(); ++r)
      if (t7.text(r, t7.column_index("parameter")) == param)
        return t7.number(r, t7.column_index(layer));
    FAIL("no parameter " << param);
    return 0.0;
  };
  const char* layers[3] = {"SSL", "MSL", "DSL"};
  const double theta[3] = {28.34, 26.85, 24.56};  // Section 2.3.1
  const double shear[3] = {63.33, 65.91, 73.05};  // Section 2.3.2
  const auto ccd = ccd_fit();
  const auto bbd = bbd_fit();
  const auto shear_coding = level_coding("table2_shear_levels.csv");
  const char* aor_param[3] = {"rolling_friction_soil_soil", "static_friction_soil_steel",
                              "surface_energy"};
  const char* shear_param[4] = {"normal_stiffness_per_area", "shear_stiffness_per_area",
                                "normal_strength", "shear_strength"};
  for (int l = 0; l < 3; ++l) {
    INFO("layer " << layers[l]);
    Eigen::Vector3d xa;
    for (int j = 0; j < 3; ++j) xa(j) = kCcdCoding[j].to_coded(value(aor_param[j], layers[l]));
    CHECK(std::abs(ccd.model.predict(xa) - theta[l]) < 0.05);
    Eigen::Vector4d xs;
    for (int j = 0; j < 4; ++j) xs(j) = shear_coding[j].to_coded(value(shear_param[j], layers[l]));
    CHECK(std::abs(bbd.model.predict(xs) - shear[l]) < 0.01);
    CHECK(xs.cwiseAbs().maxCoeff() <= 1.0);

    // Our inverse solve hits the targets exactly, inside the coded box.
    for (int which = 0; which < 2; ++which) {
      const auto& m = which == 0 ? ccd.model : bbd.model;
      const double target = which == 0 ? theta[l] : shear[l];
      const auto r = inverse_solve(m, target);
      REQUIRE(r.reachable());
      for (const auto& s : r.solutions) {
        CHECK(std::abs(m.predict(s.x) - target) < 1e-8);
        CHECK(s.x.cwiseAbs().maxCoeff() <= 1.0 + 1e-12);
      }
    }
  }
}
