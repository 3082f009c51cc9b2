// The calibration report lists its pictures or says why they were not drawn
// (calibration/pipeline/calibration_report.cpp; split from test_calibrate.cpp, issue #22).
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

TEST_CASE("calibrate_report_lists_the_pictures_or_says_why_they_were_not_drawn", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors).string());
  auto eval = [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) out.push_back(evaluate_one(job, nullptr));
    return out;
  };
  int calls = 0;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", eval,
                                               [&](const fs::path& dir, const nlohmann::ordered_json& cj, const calibration::FitResult& fit) {
                                                 ++calls;
                                                 CHECK(dir == d.p / "out");
                                                 CHECK(cj["solutions"].size() == 2);
                                                 CHECK(fit.n == static_cast<int>(cj["runs"].get<long long>()));
                                                 return trench::calibration_pipeline::CalibrationPictures{{"effects.png", "contours_surface.png"}, ""};
                                               });
  CHECK(calls == 1);
  CHECK(j["pictures"].size() == 2);
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("![effects.png](effects.png)") && Catch::Contains("![contours_surface.png](contours_surface.png)"));
  const auto k = trench::calibration_pipeline::run_calibration(plan, d.p / "out2", eval, [](const fs::path&, const nlohmann::ordered_json&, const calibration::FitResult&) {
    return trench::calibration_pipeline::CalibrationPictures{{}, "no X display (test)"};
  });
  CHECK(k["pictures_skipped"].get<std::string>() == "no X display (test)");
  std::ifstream f2(d.p / "out2" / "REPORT.md");
  std::stringstream s2;
  s2 << f2.rdbuf();
  CHECK_THAT(s2.str(), Catch::Contains("Not drawn: no X display (test)"));
}
