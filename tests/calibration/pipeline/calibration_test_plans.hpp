#pragma once
// Plan fragments shared by the calibration pipeline's tests (test_calibrate.cpp,
// test_calibrate_envelope.cpp, test_calibration_pictures.cpp): three [[calibration.factors]], a
// screen with an ascent, and the base case of an envelope plan.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace calibration_test_plans {

// cases/lab/shear_tiny.toml at the four stresses of an envelope, sheared slowly enough for
// 25 kPa (I <= 1e-3), written as DIR/base.toml.
inline void write_envelope_base_case(const std::filesystem::path& dir) {
  std::ifstream in(std::filesystem::path(TRENCH_SOURCE_DIR) / "cases/lab/shear_tiny.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("normal_stress_kPa = [100]"), 25, "normal_stress_kPa = [25, 50, 100, 200]");
  text.replace(text.find("shear_speed = 0.04"), 18, "shear_speed = 0.015");
  std::ofstream(dir / "base.toml") << text;
}

inline const char* kFactors = R"(
[[calibration.factors]]
name = "X3"
key = "rolling_friction"
low = 0.1
high = 0.3
[[calibration.factors]]
name = "X5"
key = "steel_static_friction"
low = 0.3
high = 0.5
[[calibration.factors]]
name = "X7"
key = "surface_energy"
low = 5
high = 15
)";

inline const char* kScreen = R"(
[calibration.screen]
runs = 12
replicates = 1
[[calibration.screen.factors]]
name = "X1"
key = "restitution"
low = 0.2
high = 0.8
[[calibration.screen.factors]]
name = "X3"
key = "rolling_friction"
low = 0.1
high = 0.3
[[calibration.screen.factors]]
name = "X5"
key = "steel_static_friction"
low = 0.3
high = 0.5
[[calibration.screen.factors]]
name = "X7"
key = "surface_energy"
low = 5
high = 15
[calibration.ascent]
steps = 5
lead_step = 0.5
)";

}  // namespace calibration_test_plans
