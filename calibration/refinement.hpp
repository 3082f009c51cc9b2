#pragma once
// The refinement of a response-surface calibration against the DEM itself (issue #5 §3): each
// step re-solves the fit for a corrected target, the DEM measures the step, and the next target
// comes from the steps so far. The fit's target ("model target") and the DEM's mean at each step
// lie on a line DEM = a + b (model target) near the solution; b far from 1 (the DEM responds
// more strongly than the fit) makes a plain bias correction oscillate, so the line is used once
// it is known. No DEM here: the pipeline (calibration/pipeline/calibrate.cpp) runs the steps.
#include <string>
#include <vector>

namespace calibration {

/// One measured step: the fit's target there, the DEM mean and its standard error (0: unknown;
/// then every step weighs the same and the slope is taken as exact).
struct RefinePoint {
  double model_target = 0, mean = 0, se = 0;
};
struct RefineStep {
  double model_target = 0;
  double slope = 1, slope_se = 0;
  std::string rule;
};

/// The next step's model target from one layer's steps so far (step 0 = (target, DEM at the first
/// solution)). One step: the bias correction, last model target + (target - last DEM mean). Two or
/// more: the weighted least-squares line through all of them (weights 1 / se^2), solved for the
/// target, when its slope lies in [0.2, 5] and is known to 25 %; else the bias correction from the
/// last step. `rule` says which. Throws std::invalid_argument on an empty path.
RefineStep next_model_target(const std::vector<RefinePoint>& path, double target);

/// The pooled solution after the last step, for every layer at once: every step of a layer enters
/// (none is selected, so none is favoured by its own noise). The line of the layer's own steps
/// when its slope is in [0.2, 5] and known to 25 %; else the slope common to all layers (each
/// with its own intercept: sum of the layers' weighted cross products over the sum of their
/// weighted squares) under the same test, through the layer's weighted mean step; else slope 1
/// through that mean (the bias correction of the pooled steps). paths[t] and targets[t] belong
/// together; throws std::invalid_argument when their sizes differ or a path is empty.
std::vector<RefineStep> pooled_model_targets(const std::vector<std::vector<RefinePoint>>& paths, const std::vector<double>& targets);

}  // namespace calibration
