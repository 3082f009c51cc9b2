// The calibrate pipeline's optional stages with the closed-form response (calibrate_fixtures.hpp):
// the direct route against the response surface, the Plackett-Burman screen and the steepest
// ascent (calibration/pipeline/stages.hpp; split from test_calibrate.cpp, issue #22).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calibration/designs.hpp"
#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/lab_runs.hpp"
#include "case_io/case_reader.hpp"
#include "tests/calibration/pipeline/calibrate_fixtures.hpp"
#include "tests/calibration/pipeline/calibration_test_plans.hpp"
#include "validation/validate.hpp"

namespace fs = std::filesystem;
using trench::calibration_pipeline::CalibrationPlan;
using trench::calibration_pipeline::PointJob;
using trench::calibration_pipeline::PointResult;
using calibration_test_plans::kFactors;
using calibration_test_plans::kScreen;
using namespace calibrate_fixtures;

TEST_CASE("calibrate_direct_route_reaches_the_targets_and_is_compared_with_the_response_surface", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan(kFactors, "[calibration.direct]\nmax_evaluations = 16\nreplicates = 1\ntolerance = 0.01\n").string());
  REQUIRE(plan.direct);
  std::vector<long long> seeds;
  std::vector<std::size_t> batch_sizes;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    batch_sizes.push_back(jobs.size());
    for (const auto& job : jobs) {
      seeds.push_back(toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL));
      out.push_back(evaluate_one(job, nullptr));
    }
    return out;
  });
  REQUIRE(j.contains("direct"));
  const auto& dj = j["direct"];
  REQUIRE(dj["solutions"].size() == 2);
  long long runs = 0;
  for (const auto& s : dj["solutions"]) {
    CHECK(s["stop"].get<std::string>() == "stop value reached");
    CHECK(s["evaluations"].get<long long>() <= 16);
    CHECK(std::abs(s["verification_error"].get<double>()) <= 0.01);
    const auto& st = s["settings"];
    CHECK(response(st["rolling_friction"], st["steel_static_friction"], st["surface_energy"]) ==
          Approx(s["verified"].get<double>()).epsilon(1e-12));   // verified at the settings it reports
    runs += s["dem_runs"].get<long long>();
  }
  CHECK(dj["dem_runs"].get<long long>() == runs);
  // design (16) + verification (2) batches, then per target one batch per evaluation and one verification
  CHECK(batch_sizes.size() == 2 + static_cast<std::size_t>(runs));
  CHECK(seeds[18] == plan.base_seed + 2000);   // first evaluation of the first target: the box centre
  const long long e1 = dj["solutions"][0]["evaluations"].get<long long>();
  CHECK(seeds[18 + static_cast<std::size_t>(e1)] == plan.base_seed + 3000);       // its verification
  CHECK(seeds[18 + static_cast<std::size_t>(e1) + 1] == plan.base_seed + 2100);   // second target, first evaluation
  REQUIRE(j["routes"].size() == 2);
  CHECK(j["routes"][0]["dem_runs"].get<long long>() == 18);
  CHECK(j["routes"][1]["dem_runs"].get<long long>() == runs);
  CHECK(fs::exists(d.p / "out" / "direct.csv"));
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("The two routes"));
  // a budget below BOBYQA's start set is refused, naming the key
  CHECK_THROWS_WITH(trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "[calibration.direct]\nmax_evaluations = 5\n").string()),
                    Catch::Contains("max_evaluations"));
}
TEST_CASE("calibrate_screen_finds_the_factors_that_matter_and_the_ascent_climbs_toward_the_targets", "[calibration][apps]") {
  // In the screen and on the path the "DEM" is first-order and does not read the restitution:
  // 20 + 30 rf + 8 mu + 0.4 g, plus in the screen a scatter along the last dummy column (so the
  // dummies give an error, orthogonal to every candidate).
  // The screen must find X3, X5, X7 and not X1; the targets' mean (35) lies above the screen's
  // (33.2), so the path climbs, X3 leading (the largest coefficient), +2.27 a step: the deep
  // target (40) is best met 3 steps up, the surface one (30) at the centre.
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(std::string(kFactors) + kScreen, "", 40.0).string());
  REQUIRE(plan.screen);
  REQUIRE(plan.ascent);
  const Eigen::MatrixXd pb = calibration::plackett_burman(12);
  int n = 0;
  std::vector<std::string> labels;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      labels.push_back(job.label);
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("screen", 0) == 0 || job.label.rfind("ascent", 0) == 0) {
        const toml::table t = toml::parse(job.case_text);
        const toml::table& soil = *t["lab"]["soil"].as_table();
        r.response = 20 + 30 * soil["rolling_friction"].value_or(0.0) + 8 * soil["steel_static_friction"].value_or(0.0) +
                     0.4 * soil["surface_energy"].value_or(0.0);
        if (job.label.rfind("screen", 0) == 0) r.response += 0.05 * pb(std::stoi(job.label.substr(7)) - 1, 10);   // along the last dummy
        ++n;
      }
      out.push_back(r);
    }
    return out;
  });
  CHECK(labels.front() == "screen 1");
  REQUIRE(j.contains("screen"));
  const auto& sc = j["screen"];
  CHECK(sc["dem_runs"].get<int>() == 12);
  CHECK(sc["df"].get<int>() == 7);   // 11 columns - 4 candidates
  CHECK(sc["significant"].get<std::vector<std::string>>() == std::vector<std::string>{"X3", "X5", "X7"});
  CHECK(sc["factors"][2]["effect"].get<double>() == Approx(1.6).margin(0.1));   // 8 x (0.5 - 0.3)
  CHECK(sc["response_surface_not_significant"].empty());
  CHECK(sc["significant_not_in_response_surface"].empty());
  const auto& as = j["ascent"];
  CHECK(as["direction"].get<std::string>() == "ascent");
  CHECK(as["lead"].get<std::string>() == "X3");
  REQUIRE(as["steps"].size() == 5);
  CHECK(as["steps"][1]["mean"].get<double>() - as["steps"][0]["mean"].get<double>() == Approx(2.27).margin(0.1));
  CHECK(as["best_step_per_target"]["deep"].get<int>() == 3);
  CHECK(as["best_step_per_target"]["surface"].get<int>() == 0);
  // the restitution stays at the screen's centre on the path (not significant)
  for (const auto& st : as["steps"]) CHECK(st["settings"]["restitution"].get<double>() == Approx(0.5));
  CHECK(fs::exists(d.p / "out" / "screen.csv"));
  CHECK(fs::exists(d.p / "out" / "ascent.csv"));
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("## Screen: Plackett–Burman (12 runs × 1)") && Catch::Contains("Path of steepest ascent") &&
                           Catch::Contains("are the screen's significant ones"));
}

TEST_CASE("calibrate_ascent_climbs_on_the_factors_the_plan_names", "[calibration][apps]") {
  // factors = ["X3", "X7"]: X5 (significant) stays at the screen's centre on the path
  Dir d;
  std::string screen = kScreen;
  screen.replace(screen.find("lead_step = 0.5\n"), 16, "lead_step = 0.5\nfactors = [\"X3\", \"X7\"]\n");
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(std::string(kFactors) + screen, "", 40.0).string());
  REQUIRE(plan.ascent_factors == std::vector<std::string>{"X3", "X7"});
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      PointResult r = evaluate_one(job, nullptr);
      const toml::table t = toml::parse(job.case_text);
      const toml::table& soil = *t["lab"]["soil"].as_table();
      if (job.label.rfind("screen", 0) == 0 || job.label.rfind("ascent", 0) == 0)
        r.response = 20 + 30 * soil["rolling_friction"].value_or(0.0) + 8 * soil["steel_static_friction"].value_or(0.0) +
                     0.4 * soil["surface_energy"].value_or(0.0) + (job.label.rfind("screen", 0) == 0 ? 0.01 * (job.hash[0] % 7) : 0.0);
      out.push_back(r);
    }
    return out;
  });
  const auto& as = j["ascent"];
  CHECK(as["factors"].get<std::vector<std::string>>() == std::vector<std::string>{"X3", "X7"});
  CHECK(as["factors_from"].get<std::string>() == "the plan");
  for (const auto& st : as["steps"]) CHECK(st["settings"]["steel_static_friction"].get<double>() == Approx(0.4));
  CHECK(as["steps"][2]["settings"]["surface_energy"].get<double>() > as["steps"][0]["settings"]["surface_energy"].get<double>());
}
