#pragma once
// The calibration pipeline behind `trench-simulation calibrate --plan FILE.toml --out DIR`
// (issue #5 §3): a response-surface design over [lab.soil] parameters of a lab case, one DEM lab
// test per design point, a quadratic fit in coded units, an inverse solve for each layer's target,
// and a verification run at each solution. The DEM runs are behind an evaluator (run_lab_jobs in
// calibration/pipeline/lab_runs.hpp runs them as child processes, several at once, each cached under the hash of
// its case file), so the pipeline itself is tested with a closed-form response.
//
// Plan file (strict TOML, every error names the file, line and key):
//
//   [calibration]
//   test = "aor"                 # "aor" (response angle_deg) or "shear" (shear_strength_kPa)
//   base_case = "FILE.toml"      # a lab case (relative to the plan); points override [lab.soil]
//   design = "ccd"               # "ccd" (rotatable central composite) or "bbd" (Box-Behnken)
//   centre_points = 3
//   replicates = 1               # DEM runs per design point (new packings)
//   refine_steps = 0             # 0..3 corrected re-solves: step 1 solves the fit for the target plus
//                                # the miss the DEM measured at the first solution, later steps for the
//                                # target on the line DEM = a + b (fit's target) through the steps so far
//                                # (next_model_target), each nearest the previous solution and verified
//                                # there; the last step's solution is the calibration (seeds base + 4000 + 10 s + t + 10000 r)
//   confirm_replicates = 0       # > 0: the pooled solution of the first solution and every refinement step
//                                # (calibration::pooled_model_targets, none selected) is run with this many
//                                # fresh packings (seeds base + 5000 + t + 10000 r); that mean is the
//                                # calibration's verification
//   verify_replicates = 1        # DEM runs per verification (default: replicates); replicate r of
//                                # a verification keeps its seed whatever the count, so raising it reuses the cache
//   workers = 2                  # DEM runs at once (each on one thread)
//   normal_stress_kPa = 100      # shear: the normal stress whose peak is the response (in the base case's list)
//   envelope_kPa = [25, 50, 100, 200]   # shear, instead of normal_stress_kPa: a strength ENVELOPE
//                                # (issue #19): the peaks at all these normal stresses (each in the
//                                # base case's list) are the responses, one quadratic fit each, and a
//                                # target is a line tau = c + sigma tan(phi) or one strength per stress:
//                                #   [[calibration.targets]] layer = "surface" cohesion_kPa = 5.6 friction_angle_deg = 30
//                                #   [[calibration.targets]] layer = "deep" shear_strength_kPa = [20, 34, 62, 118]
//                                # Each layer's solution minimises sum ((fit - target) / target)^2 over the
//                                # stresses (calibration/envelope_solve.hpp); the direct route the same on
//                                # the DEM. Not with refine_steps, confirm_replicates, [calibration.screen]
//                                # or [calibration.ascent] (those are for one response). Bar: every stress
//                                # within 5 % of its target.
//   [[calibration.factors]]      # 2 to 6 of them
//   name = "X3"  key = "rolling_friction"  low = 0.1  high = 0.3    # a [lab.soil] key, natural units
//   [[calibration.targets]]      # one per layer
//   layer = "surface"  value = 28.34
//   [calibration.screen]         # optional: the paper's Plackett-Burman screen first (reported, and
//   runs = 12                    # checked against the factors above: they should be its significant ones)
//   replicates = 2  alpha = 0.05 # DEM runs per row (mean; a run that does not finish is left out)
//   [[calibration.screen.factors]]   # 2 to runs - 3 candidates; the other columns are dummies
//   name = "X1"  key = "restitution"  low = 0.2  high = 0.8
//   [calibration.ascent]         # optional, after the screen: steepest ascent toward the targets' mean
//   steps = 6  lead_step = 0.4  replicates = 2   # points s = 0..steps-1 (coded screen units), DEM at each
//   factors = ["X3", "X5", "X7"] # optional: the screen factors to climb on (default: the significant ones)
//   [calibration.direct]         # optional: also the direct route, BOBYQA on the DEM response
//   max_evaluations = 16         # per target (>= 2k + 2); each evaluation = `replicates` DEM runs
//   replicates = 2               # DEM runs per evaluation (new packings), their mean is the response
//   tolerance = 0.01             # stop when |mean - target| / target <= tolerance
//   The direct route starts at the box centre (independent of the response surface), and its best
//   point is verified like the response surface's solutions, by `verify_replicates` ([calibration]) fresh
//   runs; the report compares both routes by DEM runs spent and verification error.
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "calibration/regression.hpp"

namespace trench::calibration_pipeline {

struct CalibrationFactor {
  std::string name, key;   // label (X3) and the [lab.soil] key it sets
  double low = 0, high = 0;
  double centre() const { return 0.5 * (low + high); }
  double half_range() const { return 0.5 * (high - low); }
};

struct CalibrationTarget {
  std::string layer;
  double value = 0;                // one response (0 for an envelope plan)
  // an envelope plan: the target strength at each of plan.envelope_kPa (kPa), and the line it
  // came from when given as cohesion and friction angle (NaN when given as points)
  std::vector<double> envelope;
  double cohesion_kPa = std::nan(""), friction_angle_deg = std::nan("");
};

struct CalibrationPlan {
  std::string path, test, base_case, response, design;
  std::string base_text;     // the base case file as read once by load_calibration_plan
  std::string response_at;   // shear: the normal stress (kPa, as `lab shear` keys it) whose peak is the response
  std::vector<double> envelope_kPa;        // an envelope plan: its normal stresses (kPa), increasing; else empty
  std::vector<std::string> envelope_keys;  // the same as `lab shear` keys them in summary.json ("%g")
  bool envelope() const { return !envelope_kPa.empty(); }
  std::size_t responses() const { return envelope() ? envelope_kPa.size() : 1; }
  int centre_points = 3, workers = 1, replicates = 1, verify_replicates = 1;
  int refine_steps = 0;      // bias-corrected re-solves after the verification (see run_calibration)
  int confirm_replicates = 0;   // > 0: the pooled solution of all steps run with fresh packings (the calibration's verification)
  long long base_seed = 1;   // the base case's [lab] seed
  std::vector<CalibrationFactor> factors;
  std::vector<CalibrationTarget> targets;
  // layer_parameters: per layer, the [lab.soil] values fixed in its verification, refinement and
  // direct-route runs (empty: none)
  std::string layer_parameters;
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> layer_fixed;
  // [calibration.screen] (optional): a Plackett-Burman screen of candidate factors, the paper's
  // first stage; its dummy columns give the effects' error
  bool screen = false;
  int screen_runs = 12, screen_replicates = 1;
  double screen_alpha = 0.05;
  std::vector<CalibrationFactor> screen_factors;
  // [calibration.ascent] (optional, needs the screen): the path of steepest ascent (or descent)
  // from the screen's first-order model of its significant factors, toward the targets' mean
  bool ascent = false;
  int ascent_steps = 6, ascent_replicates = 1;
  double ascent_lead_step = 0.4;   // coded units of the screen, for the lead factor
  std::vector<std::string> ascent_factors;   // screen factors to climb on (empty: the significant ones)
  // the direct route ([calibration.direct]); direct = false without that table
  bool direct = false;
  int direct_max_evaluations = 16, direct_replicates = 2;
  double direct_tolerance = 0.01;
};

/// Reads and checks a plan (CaseError naming the file, line and key). Also loads the base case
/// (it must be a valid lab case with a [lab.<test>] table) and checks that every design point's
/// settings are valid values of their keys (no negative friction at a CCD axial point).
CalibrationPlan load_calibration_plan(const std::string& path);

/// One DEM lab test to run: the case file's text (the base case with the point's [lab.soil]
/// settings, and for a verification the target's layer) and its hash, the cache key.
struct PointJob {
  std::string label;       // "design 7" or "verify surface"
  std::string case_text;
  std::string hash;        // fnv1a of test, case text and version
  bool may_fail = false;   // a verification replicate: if it does not finish (a pile that does not
                           // settle) it is left out of the mean and named in the report
};
struct PointResult {
  double response = 0;             // the response (an envelope plan: NaN, see `responses`)
  std::vector<double> responses;   // every response: {response}, or an envelope plan's strength at each stress (kPa)
  bool cached = false;
  double wall_seconds = 0;
  std::string run_dir;     // where its outputs are
  bool failed = false;     // only for a job that may fail
  std::string error;       // then: why (the run's error line)
};
/// Runs a batch (in parallel if it can); throws std::runtime_error naming the failed job(s) that
/// may not fail, and marks the others `failed`.
using Evaluator = std::function<std::vector<PointResult>(const std::vector<PointJob>&)>;

/// The coded design of the plan (rows = runs).
Eigen::MatrixXd plan_design(const CalibrationPlan& plan);

/// The lab case text for one point: natural values of the factors in plan order; `layer` empty
/// keeps the base case's layer; `seed` >= 0 replaces the base case's [lab] seed. The pipeline
/// gives replicate r of design run i (0-based) the seed base_seed + i + 10000 r, so that the
/// centre points and replicates are new packings and estimate the DEM's scatter (the pure error),
/// and replicate r of verification t the seed base_seed + 1000 + t + 10000 r: a verification is a
/// fresh packing, not a replay of a design run. With a `layer`, that layer's `layer_fixed` values
/// are set too (before the factors).
std::string point_case_text(const CalibrationPlan& plan, const std::vector<double>& natural,
                            const std::string& layer = "", long long seed = -1);
/// The same for any [lab.soil] settings (key, natural value), in order (the screen's points).
std::string settings_case_text(const CalibrationPlan& plan, const std::vector<std::pair<std::string, double>>& settings,
                               const std::string& layer = "", long long seed = -1);

/// The job for one point: its case text (settings_case_text) and the cache key, the hash of the
/// test, the text and the version.
PointJob make_point_job(const CalibrationPlan& plan, const std::string& label,
                        const std::vector<std::pair<std::string, double>>& settings, const std::string& layer = "",
                        long long seed = -1);

/// The mean (and sd) of a point's finished runs; the runs that did not finish are listed
/// ({run_dir, error}). Throws std::runtime_error naming `what` when none finished.
struct Verification {
  std::vector<double> runs;
  std::vector<std::string> run_dirs;
  double mean = 0, sd = 0;
  nlohmann::ordered_json not_finished = nlohmann::ordered_json::array();
};
Verification verification_of(const std::vector<PointResult>& rs, const std::string& what);

/// The screen and the ascent of the plan ([calibration.screen], [calibration.ascent]): runs them
/// through `evaluate` (seeds base + 6000 + row + 10000 r and base + 7000 + step + 10000 r; a run
/// that does not finish is left out of its row's mean), writes DIR/screen.csv and DIR/ascent.csv,
/// appends their sections to `md` and returns {"screen": ..., "ascent": ...} (null when not asked).
/// Throws std::runtime_error when no run of a screen row finished.
nlohmann::ordered_json run_screen_and_ascent(const CalibrationPlan& plan, const std::filesystem::path& out_dir,
                                             const Evaluator& evaluate, std::ostream& md);

/// The calibrated layers as a trench case fragment: one [[soil_bin.layers]] per target (name,
/// the paper's depths, the layer_parameters values, the calibrated settings), written by the
/// pipeline as DIR/layers.toml.
std::string layers_fragment(const CalibrationPlan& plan, const nlohmann::ordered_json& solutions);

/// The pictures of the report, drawn by the caller (apps/calibration_pictures.hpp draws them through
/// viz_offscreen/; this library does not depend on VTK).
struct CalibrationPictures {
  std::vector<std::string> files;   // written, relative to the folder
  std::string skipped;              // why nothing was drawn (empty when drawn)
};

/// Draws the report's pictures into a folder (apps/calibration_pictures.hpp's
/// draw_calibration_pictures, or a stand-in in tests).
using PictureFn = std::function<CalibrationPictures(const std::filesystem::path&, const nlohmann::ordered_json&,
                                                    const calibration::FitResult&)>;

/// The whole pipeline (with the direct route when the plan asks); writes DIR/design.csv,
/// DIR/direct.csv (direct route), DIR/calibration.json, DIR/parameters.toml, DIR/layers.toml
/// (layers_fragment) and DIR/REPORT.md (each atomically) and returns calibration.json's content. With `pictures`,
/// the PNGs it draws are listed in calibration.json (`pictures`, or `pictures_skipped` with the
/// reason) and shown in REPORT.md.
nlohmann::ordered_json run_calibration(const CalibrationPlan& plan, const std::filesystem::path& out_dir,
                                       const Evaluator& evaluate, const PictureFn& pictures = {});

/// The pipeline of an envelope plan (run_calibration calls it for one; run_envelope.cpp): the
/// design, one fit per normal stress, each layer's least-squares solution verified by the DEM, the
/// direct route when asked; the same files as run_calibration, calibration.json with
/// "mode": "envelope". The pictures get the fit at the stress nearest 100 kPa.
nlohmann::ordered_json run_envelope_calibration(const CalibrationPlan& plan, const std::filesystem::path& out_dir,
                                                const Evaluator& evaluate, const PictureFn& pictures = {});

/// The Mohr-Coulomb line tau = c + sigma tan(phi) through (sigma, tau) points by least squares
/// (lab::fit_mohr_coulomb, in kPa and degrees; r2 of the fit); std::invalid_argument without two
/// distinct stresses.
struct EnvelopeLine {
  double cohesion_kPa = 0, friction_angle_deg = 0, r2 = 0;
};
EnvelopeLine envelope_line(const std::vector<double>& sigma_kPa, const std::vector<double>& tau_kPa);

}  // namespace trench::calibration_pipeline
