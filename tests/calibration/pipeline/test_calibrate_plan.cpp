// The calibrate plan's refusals name the key (calibration/pipeline/calibrate.cpp), with and without
// a screen (split from test_calibrate.cpp, issue #22).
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

TEST_CASE("calibrate_plan_errors_name_the_key", "[calibration][apps]") {
  Dir d;
  auto err = [&](const std::string& factors, const std::string& extra = "") {
    try {
      trench::calibration_pipeline::load_calibration_plan(d.plan(factors, extra).string());
    } catch (const trench::cases::CaseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // a CCD axial point at a negative surface energy
  std::string f = kFactors;
  f.replace(f.find("low = 5"), 7, "low = 1");
  CHECK_THAT(err(f), Catch::Contains("X7") && Catch::Contains("surface_energy") && Catch::Contains("axial"));
  f = kFactors;
  f.replace(f.find("\"surface_energy\""), 16, "\"surface_energi\"");
  CHECK_THAT(err(f), Catch::Contains("key") && Catch::Contains("plan.toml"));
  f = kFactors;
  f.replace(f.find("high = 15"), 9, "high = 4");
  CHECK_THAT(err(f), Catch::Contains("low < high"));
  CHECK_THAT(err(kFactors, "workers = 0\n"), Catch::Contains("workers"));
  CHECK_THAT(err(kFactors, "verify_replicates = 0\n"), Catch::Contains("verify_replicates") && Catch::Contains("[1, 50]"));
  CHECK_THAT(err(kFactors, "refine_steps = 4\n"), Catch::Contains("refine_steps") && Catch::Contains("[0, 3]"));
  CHECK_THAT(err(kFactors, "confirm_replicates = -1\n"), Catch::Contains("confirm_replicates") && Catch::Contains("[0, 50]"));
  CHECK_THAT(err(kFactors, "colour = 1\n"), Catch::Contains("colour"));
}
TEST_CASE("calibrate_screen_plan_errors_name_the_key", "[calibration][apps]") {
  Dir d;
  auto err = [&](const std::string& extra) {
    try {
      trench::calibration_pipeline::load_calibration_plan(d.plan(std::string(kFactors) + extra).string());
    } catch (const trench::cases::CaseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(err("[calibration.ascent]\nsteps = 4\n"), Catch::Contains("calibration.ascent") && Catch::Contains("[calibration.screen] first"));
  CHECK_THAT(err("[calibration.screen]\nruns = 16\n"), Catch::Contains("runs") && Catch::Contains("12, 20 or 24"));
  {
    std::string screen = kScreen;
    screen.replace(screen.find("lead_step = 0.5\n"), 16, "lead_step = 0.5\nfactors = [\"X9\"]\n");
    CHECK_THAT(err(screen), Catch::Contains("factors") && Catch::Contains("X9 is not one"));
  }
  std::string many = "[calibration.screen]\n";
  const char* keys[] = {"density", "shear_modulus", "youngs_modulus", "restitution", "static_friction", "rolling_friction", "rolling_damping",
                        "surface_energy", "steel_restitution", "steel_static_friction"};
  for (int i = 0; i < 10; ++i)
    many += "[[calibration.screen.factors]]\nname = \"S" + std::to_string(i) + "\"\nkey = \"" + keys[i] + "\"\nlow = 0.1\nhigh = 0.2\n";
  CHECK_THAT(err(many), Catch::Contains("2 to 9 candidates"));
  CHECK_THAT(err("[calibration.screen]\n[[calibration.screen.factors]]\nname = \"A\"\nkey = \"restitution\"\nlow = 0.1\nhigh = 0.2\n"
                 "[[calibration.screen.factors]]\nname = \"B\"\nkey = \"static_friction\"\nlow = -0.1\nhigh = 0.2\n"),
             Catch::Contains("static_friction") && Catch::Contains(">= 0"));
}
