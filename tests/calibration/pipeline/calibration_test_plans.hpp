#pragma once
// Plan fragments shared by the calibration pipeline's tests (test_calibrate.cpp,
// test_calibration_pictures.cpp): three [[calibration.factors]] and a screen with an ascent.
namespace calibration_test_plans {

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
