#pragma once
// The pictures of the calibration report (`trench-simulation calibrate`, issue #5 §3), drawn
// from calibration.json and the fitted response surface through viz_offscreen/:
//   effects.png          the fitted terms' |t| in Pareto order, with the two-sided 5 % critical
//                        value of t (residual degrees of freedom): which terms matter
//   contours_<layer>.png the fitted response over the two factors with the largest linear |t|
//                        (the others at the layer's solution), the target's contour in black and
//                        the calibrated point
//   verification.png     each layer's verification error (DEM mean - target) / target in %, with
//                        the sd of its runs as a whisker, for every refinement step and the direct
//                        route, against the +-3 % bar
// Without an X display nothing is drawn and `skipped` says why.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/pipeline/calibrate.hpp"   // CalibrationPictures
#include "calibration/regression.hpp"

namespace trench::apps {

using calibration_pipeline::CalibrationPictures;

/// `j` is calibration.json's content (factors, solutions, refinement, direct), `fit` the
/// response surface it reports.
CalibrationPictures draw_calibration_pictures(const std::filesystem::path& dir, const nlohmann::ordered_json& j,
                                              const calibration::FitResult& fit);

/// The two factors (indices into the plan's factors) with the largest |t| of their linear terms,
/// the larger first: the axes of the contour plots.
std::pair<int, int> contour_axes(const calibration::FitResult& fit);

}  // namespace trench::apps
