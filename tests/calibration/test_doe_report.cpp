// The logic behind `doe screen` / `doe fit`, through the library functions.
#include "calibration/doe_report.hpp"
#include "printed.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace calibration;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("calibration_test_" + name + "_" +
                                              std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

nlohmann::ordered_json read_json(const fs::path& p) {
  std::ifstream in(p);
  REQUIRE(in);
  return nlohmann::ordered_json::parse(in);
}

}  // namespace

TEST_CASE("doe screen: Table 3 to screen.json", "[calibration][doe]") {
  const auto t = read_numeric_csv(calib_test::paper_file("table3_pb_aor.csv"));
  ScreenRequest req;
  req.response = "theta_deg";
  req.dummies = split_list("X8, X9,X10,X11");
  const auto r = run_screen(t, req);
  const auto dir = fresh_dir("screen");
  write_json_atomic(dir, "screen.json", screen_to_json(r, req));
  const auto j = read_json(dir / "screen.json");
  CHECK(j["significant"] == nlohmann::json({"X3", "X5", "X7"}));
  CHECK(j["df"] == 4);
  CHECK(calib_test::rounds_to(j["factors"]["X5"]["effect"].get<double>(), "7.665"));
  CHECK(j["factors"]["X5"]["significant"] == true);
  CHECK(j["factors"]["X1"]["significant"] == false);
  CHECK(j["factors"]["X7"]["p"].get<double>() < 0.05);
  CHECK(j["dummies"].size() == 4);
  CHECK_FALSE(j["factors"].contains("X8"));
  // Only the final file is left in the folder.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("doe screen: bad requests", "[calibration][doe]") {
  const auto t = read_numeric_csv(calib_test::paper_file("table3_pb_aor.csv"));
  ScreenRequest req;
  req.response = "theta";
  req.dummies = {"X8"};
  CHECK_THROWS_WITH(run_screen(t, req), Contains("no column named 'theta'"));
  req.response = "theta_deg";
  req.dummies = {"X99"};
  CHECK_THROWS_WITH(run_screen(t, req), Contains("no column named 'X99'"));
  req.dummies = {};
  CHECK_THROWS_WITH(run_screen(t, req), Contains("at least one dummy"));
  req.dummies = {"X8"};
  req.factors = {"X1", "X2"};
  CHECK_THROWS_WITH(run_screen(t, req), Contains("dummy column 'X8' is not among the factor"));
  CHECK_THROWS_WITH(split_list("X8,,X9"), Contains("empty item"));
  // A three-level column is not a two-level screening design.
  const auto bbd = read_numeric_csv(calib_test::paper_file("table6_bbd_shear.csv"));
  ScreenRequest b{"M_kPa", {"X15"}, {}, 0.05};
  CHECK_THROWS_WITH(run_screen(bbd, b), Contains("more than two levels"));
}

TEST_CASE("doe fit: Table 5 with natural-unit coding to fit.json", "[calibration][doe]") {
  const auto t = read_numeric_csv(calib_test::paper_file("table5_ccd_aor.csv"));
  FitRequest req;
  req.response = "theta_deg";
  req.coding = parse_coding_list("X3=0.18:0.02,X5=0.36:0.04,X7=8.4:1.6");
  req.model = parse_model_kind("quadratic");
  const auto f = run_fit(t, req);
  const auto dir = fresh_dir("fit");
  write_json_atomic(dir, "fit.json", fit_to_json(f, req));
  const auto j = read_json(dir / "fit.json");
  std::vector<std::string> keys;
  for (const auto& [k, v] : j["coefficients"].items()) keys.push_back(k);
  CHECK(keys == std::vector<std::string>{"1", "X3", "X5", "X7", "X3*X5", "X3*X7", "X5*X7",
                                         "X3^2", "X5^2", "X7^2"});
  CHECK(calib_test::rounds_to(j["coefficients"]["X3*X5"].get<double>(), "0.4875"));
  for (const char* k : {"r2", "adj_r2", "pred_r2", "model_F", "model_p", "lack_of_fit_p"})
    CHECK(j[k].is_number());
  CHECK(j["r2"].get<double>() > j["adj_r2"].get<double>());
  CHECK(j["adj_r2"].get<double>() > j["pred_r2"].get<double>());
  CHECK(j["p"]["X3"].get<double>() < 1e-4);
  CHECK(j["terms"]["X7^2"]["F"].get<double>() ==
        Approx(std::pow(j["terms"]["X7^2"]["t"].get<double>(), 2)));
  CHECK(j["factors"][2]["half_range"] == 1.6);

  // Without the coding the same data fit in natural units give other coefficients.
  FitRequest raw = req;
  raw.coding.clear();
  CHECK(std::abs(run_fit(t, raw).model.coefficient("X3") - f.model.coefficient("X3")) > 1.0);
  // A linear model has no interaction keys; lack of fit then carries the curvature.
  FitRequest lin = req;
  lin.model = ModelKind::linear;
  const auto jl = fit_to_json(run_fit(t, lin), lin);
  CHECK_FALSE(jl["coefficients"].contains("X3*X5"));
  CHECK(jl["coefficients"].size() == 4);
  fs::remove_all(dir);
}

TEST_CASE("doe fit: bad requests", "[calibration][doe]") {
  const auto t = read_numeric_csv(calib_test::paper_file("table5_ccd_aor.csv"));
  FitRequest req;
  req.response = "theta_deg";
  req.coding = {{"X9", 0.0, 1.0}};
  CHECK_THROWS_WITH(run_fit(t, req), Contains("coding given for 'X9', which is not a factor"));
  req.coding = {};
  req.factors = {"X3", "theta_deg"};
  CHECK_THROWS_WITH(run_fit(t, req), Contains("both the response and a factor"));
  req.factors = {"X3", "X3"};
  CHECK_THROWS_WITH(run_fit(t, req), Contains("listed twice"));
  // Not enough distinct runs for a quadratic in these two columns? X3 and X5 have 5 levels each:
  // fine. But a quadratic in a two-level column is not estimable.
  const auto pb = read_numeric_csv(calib_test::paper_file("table3_pb_aor.csv"));
  FitRequest q{"theta_deg", {}, ModelKind::quadratic, {"X1", "X2"}};
  CHECK_THROWS_WITH(run_fit(pb, q), Contains("cannot estimate"));
  CHECK_THROWS_AS(write_json_atomic("/proc/calibration_no_dir", "x.json", nlohmann::ordered_json{}),
                  std::runtime_error);
}
