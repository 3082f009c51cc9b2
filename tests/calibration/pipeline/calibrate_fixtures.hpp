#pragma once
// What the calibrate pipeline's tests with a closed-form response share (test_calibrate.cpp,
// test_calibrate_stages.cpp, test_calibrate_plan.cpp, test_calibration_report.cpp,
// test_lab_runs.cpp; split of test_calibrate.cpp, issue #22): a temporary folder with the tiny
// angle-of-repose base case and a plan, and the closed-form "DEM" that answers a point's job.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "calibration/pipeline/calibrate.hpp"

namespace calibrate_fixtures {

namespace fs = std::filesystem;
using trench::calibration_pipeline::PointJob;
using trench::calibration_pipeline::PointResult;


struct Dir {
  fs::path p;
  Dir() {
    p = fs::temp_directory_path() / ("trench_calibrate_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    fs::copy_file(fs::path(TRENCH_SOURCE_DIR) / "cases/lab/aor_tiny.toml", p / "base.toml");
  }
  ~Dir() { fs::remove_all(p); }
  fs::path plan(const std::string& factors, const std::string& extra = "", double deep_target = 36.0) const {
    std::ofstream(p / "plan.toml") << "[calibration]\ntest = \"aor\"\nbase_case = \"base.toml\"\ndesign = \"ccd\"\n"
                                      "centre_points = 2\n" << extra << factors
                                   << "[[calibration.targets]]\nlayer = \"surface\"\nvalue = 30.0\n"
                                      "[[calibration.targets]]\nlayer = \"deep\"\nvalue = " << deep_target << "\n";
    return p / "plan.toml";
  }
};

// The closed-form "DEM": a quadratic in the natural settings.
inline double response(double rf, double mu, double g) { return 20 + 30 * rf + 8 * mu + 0.4 * g + 40 * rf * rf - 0.01 * g * g + 2 * rf * g; }

inline PointResult evaluate_one(const PointJob& j, std::vector<std::string>* layers) {
  toml::table t = toml::parse(j.case_text);
  const toml::table& soil = *t["lab"]["soil"].as_table();
  if (layers) layers->push_back(t["lab"]["layer"].value_or(std::string()));
  PointResult r;
  r.response = response(soil["rolling_friction"].value_or(-1.0), soil["steel_static_friction"].value_or(-1.0),
                        soil["surface_energy"].value_or(-1.0));
  r.run_dir = "runs/" + j.hash;
  return r;
}


}  // namespace calibrate_fixtures
