#pragma once
// Validation against the field (issue #6) behind `trench-simulation validate [--quick] --out DIR`:
// the six lab verifications (three layers x angle of repose and shear strength) re-run with the
// parameters and the particle size the trench case uses, Mohr-Coulomb lines from the shear tests,
// the field trench (cases/trench_field.toml) and its convergence variants (particle size, bin
// width), the analytical draft of the universal earthmoving equation (validation/earthmoving.hpp),
// and a report comparing each quantity with the field and with the paper's own error.
//
// Plan file (strict TOML; every error names the file, line and key):
//
//   [validation]
//   trench_case = "../trench_field.toml"   # relative to the plan
//   aor_case = "../lab/aor_25mm.toml"      # lab geometry (scaled to the trench's particle size)
//   shear_case = "../lab/shear_25mm.toml"
//   normal_stress_kPa = [50, 100, 150]     # shear tests per layer (Mohr-Coulomb line)
//   verify_stress_kPa = 100                # the one compared with the targets (in the list)
//   shear_speed = 0.035                    # m/s, optional: replaces the lab case's (quasi-static
//                                          # at the lowest stress: the lab test checks the bound)
//   lab_replicates = 3                     # runs per Mohr-Coulomb shear test (new packings: seed + 5000 + 10000 r), mean
//   verify_replicates = 16                 # runs per lab verification (default lab_replicates): the angle
//                                          # of repose, and the shear strength at verify_stress_kPa in the
//                                          # lab case's own conditions (its shear speed, one stress per
//                                          # specimen), as the calibration verified them
//   trench_replicates = 8                  # the field trench on this many bins (soil_bin.seed + 1000 r,
//                                          # r = 0 ... n-1): the field quantities are their means
//   workers = 2                            # DEM runs at once, one thread each
//   field_bound = 0.10  lab_bound = 0.03   # relative errors
//   rake_deg = 30                          # the tool's rake for the earthmoving equation
//   [field]    draft_force_N = 1526.94  trench_width_mm = 249.6  ridge_height_mm = 52.8
//   [paper]    draft_force_N = 1639.12  draft_force_error = 0.0684  trench_width_error = 0.0276
//              ridge_height_error = 0.0304  shear_errors = [0.0138, 0.0253, 0.0284]
//   [targets]  aor_deg = [28.34, 26.85, 24.56]  shear_kPa = [63.33, 65.91, 73.05]   # top-down layers
//   [[variants]]                           # the trench case with some keys replaced
//   label = "20 mm particles"  kind = "particle size"   # or "bin width", "evidence"
//   soil_bin = { coarse_grain_diameter = 0.02 }        # tables of the trench case, keys replaced
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace trench::validation {

struct ValidationVariant {
  std::string label, kind;
  toml::table overrides;   // {soil_bin = {...}, trench = {...}, ...}
};

struct ValidationPlan {
  std::string path;
  std::string trench_case, aor_case, shear_case;    // resolved paths
  std::string trench_text, aor_text, shear_text;    // as read once
  std::vector<double> normal_stress_kPa{50, 100, 150};
  double verify_stress_kPa = 100;
  double shear_speed = 0;                          // m/s; 0 = the shear case's
  int workers = 2, lab_replicates = 1;
  int verify_replicates = 1;                       // runs per lab verification
  int trench_replicates = 1;                       // bins of the field trench (other soil_bin seeds)
  bool bins_from_command_line = false;             // trench_replicates set by `validate --bins` (the report names it)
  double field_bound = 0.10, lab_bound = 0.03;
  double rake_deg = 30;
  double field_draft_N = 0, field_width_mm = 0, field_ridge_mm = 0;
  double paper_draft_N = 0, paper_draft_error = 0, paper_width_error = 0, paper_ridge_error = 0;
  std::vector<double> paper_shear_errors;          // per layer, may be empty
  std::vector<double> aor_targets, shear_targets;  // per layer, top-down
  std::vector<ValidationVariant> variants;
};

ValidationPlan load_validation_plan(const std::string& path);

/// The trench case text of the main run (variant null) or of a variant: the trench case with the
/// includes expanded, the variant's keys replaced and relative paths (tool.mesh, trench.soil_bin_file) made absolute.
/// Checked: it must load as a trench case (CaseError naming the plan and the variant otherwise).
/// `bin` r > 0 (main run only) builds the bin on soil_bin.seed + kTrenchBinSeedStep r: the same
/// case on another realization of the packing and its bonds (r = 0 is the case as written).
std::string trench_run_text(const ValidationPlan& plan, const ValidationVariant* variant, int bin = 0);

/// The step between the soil_bin seeds of the field trench's bins (diagnose's replicate bin lies
/// at +500, so the two never share a bin).
inline constexpr long long kTrenchBinSeedStep = 1000;

/// The offset of validate's lab seeds within each block of 10000 (see lab_run_text).
inline constexpr long long kLabSeedOffset = 8000;

/// The lab case text for layer `layer` (index, top-down) of the trench case `trench_text`: the
/// lab base case of `test` ("aor" or "shear") with the trench's particle sizes (lengths of the
/// cylinder or box scaled by the ratio of mean diameters), the layer's parameters as [lab.soil],
/// bonds on in the shear box only when the trench forms bonds, and (shear) the plan's stresses.
/// Replicate r replaces the lab case's seed s by s + kLabSeedOffset + 10000 r: new packings, and
/// none of calibrate's (its seeds lie at offsets 0 to 7999 within each block of 10000: design,
/// verification, direct route, refinement, confirmation, screen, ascent), so this re-run of the
/// lab tests is independent of the calibration's own verifications.
/// `verification` (shear): only verify_stress_kPa, at the lab case's own shear speed (the
/// conditions the calibration verified in), instead of the plan's stresses and speed.
std::string lab_run_text(const ValidationPlan& plan, const std::string& test, const std::string& trench_text,
                         std::size_t layer, int replicate = 0, bool verification = false);

/// The mean of replicate lab summaries of one test: angle_deg, shear_strength_kPa (per stress),
/// cohesion_kPa, friction_angle_deg, mohr_coulomb_r2 averaged; `replicates` holds each run's
/// response and `replicate_sd` their standard deviation; the rest is the first run's.
nlohmann::json mean_lab_summary(const std::vector<nlohmann::json>& runs, const std::string& test, double verify_stress_kPa);

/// The layers of a trench case text, top-down: name and thickness within the tool's depth.
struct LayerSlice {
  std::string name;
  double top = 0, bottom = 0;
};
std::vector<LayerSlice> trench_layers(const std::string& trench_text);

/// What one validation gathered: the summaries (parsed summary.json) of its runs.
struct ValidationInputs {
  nlohmann::json trench;                       // the main run (bin 1: the case as written)
  std::vector<nlohmann::json> trench_bins;     // every bin of the main run, bin 1 first (empty: {trench})
  std::vector<nlohmann::json> variants;        // in plan order
  std::vector<nlohmann::json> aor, shear;      // per layer (shear: the Mohr-Coulomb runs)
  std::vector<nlohmann::json> shear_verify;    // per layer: the verification runs (empty: shear's)
  nlohmann::json lab_not_finished = nlohmann::json::array();   // lab runs left out: {run, dir, error}
  std::vector<LayerSlice> layers;
  double tool_depth_m = 0.18, tool_width_m = 0.245;
  int dem_runs = 0;
  double wall_seconds = 0;                     // of the DEM runs, all together (elapsed)
  bool quick = false;
};

/// validation.json: field and lab comparisons, Mohr-Coulomb, earthmoving, convergence, bars.
nlohmann::ordered_json assemble_validation(const ValidationPlan& plan, const ValidationInputs& in);

/// REPORT.md from validation.json; figure file names relative to the report.
std::string validation_report(const nlohmann::ordered_json& v, const std::vector<std::string>& figures);

/// The checks of a validation.json against its own bounds: one line per failed quantity
/// (empty = every field quantity within field_bound and every lab verification within lab_bound).
std::vector<std::string> validation_failures(const nlohmann::json& v);

}  // namespace trench::validation
