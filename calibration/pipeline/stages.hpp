#pragma once
// The stages of run_calibration (calibration/pipeline/calibrate.hpp), one function each, in the
// order it calls them; internal to the pipeline (run_calibration.cpp, calibration_report.cpp).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "calibration/direct_search.hpp"
#include "calibration/inverse.hpp"
#include "calibration/pipeline/calibrate.hpp"
#include "calibration/refinement.hpp"
#include "calibration/regression.hpp"

namespace trench::calibration_pipeline::stages {

// What every stage needs: the plan, the evaluator and the coded design.
struct Context {
  const CalibrationPlan& plan;
  const Evaluator& evaluate;
  Eigen::MatrixXd D;   // plan_design(plan)
  int n = 0, k = 0;    // design rows, factors
  int R = 1, RV = 1;   // replicates of a design run, of a verification
  std::size_t T = 0;   // targets
  Context(const CalibrationPlan& p, const Evaluator& e);
  // the job of one point: the factors' natural values `v` (plan order)
  PointJob job_for(const std::string& label, const std::vector<double>& v, const std::string& layer, long long seed) const;
};

// 1. the design, `replicates` times (replicate r of run i: seed base + i + 10000 r); writes design.csv
struct Design {
  std::vector<PointResult> res;
  Eigen::MatrixXd X;
  Eigen::VectorXd y;   // the response (an envelope plan: the first stress's)
  Eigen::MatrixXd Y;   // every response, one column each (plan.responses())
};
Design run_design(const Context& c, const std::filesystem::path& out_dir);

// 3. one solution per target, verified by the mean of `verify_replicates` DEM runs
struct Solutions {
  nlohmann::ordered_json sol = nlohmann::ordered_json::array();
  std::vector<calibration::InverseResult> inv;
  std::size_t verify_runs = 0;
};
Solutions verify_solutions(const Context& c, const calibration::FitResult& fit);

// The steps so far per target ((model target, DEM mean, its se) and the coded solution); step 0 is
// the first solution. The refinement extends them; the confirmation pools them.
struct Steps {
  std::vector<std::vector<calibration::RefinePoint>> path;
  std::vector<std::vector<Eigen::VectorXd>> x;
};
Steps first_steps(const Context& c, const Solutions& s);

// 3b. bias-corrected refinement (refine_steps); returns its DEM runs
long long refine(const Context& c, const calibration::FitResult& fit, Solutions& s, Steps& steps);

// 3c. confirmation of the pooled solution (confirm_replicates); returns its DEM runs
long long confirm(const Context& c, const calibration::FitResult& fit, Solutions& s, const Steps& steps);

// parameters.toml; `worst` = the worst verification error of the final solutions
std::string parameters_toml(const Context& c, const Solutions& s, long long refine_runs, long long confirm_runs, double& worst);

// 4. the direct route (plan.direct): BOBYQA on the DEM response; writes direct.csv
struct Direct {
  nlohmann::ordered_json json = nullptr;
  long long runs = 0;
  double worst = 0;
};
Direct run_direct(const Context& c, const std::filesystem::path& out_dir);

// Evaluation e of the direct route for target t at coded x: `direct_replicates` DEM runs (seeds
// base + 2000 + 100 t + e + 10000 r) and their mean, one per response (plan.responses()).
std::vector<double> direct_evaluation(const Context& c, std::size_t t, int e, const Eigen::VectorXd& x);

// The direct route for target t, shared by run_direct and the envelope route: BOBYQA on
// `objective` from the box centre (initial radius 0.5, the plan's budget, stop at tolerance^2),
// then its best point run `verify_replicates` times with fresh packings (seeds base + 3000 + t +
// 10000 r; a run may fail and is then left out).
struct DirectSearch {
  calibration::DirectResult result;
  Eigen::VectorXd best;
  std::vector<PointResult> verification;
};
DirectSearch direct_search(const Context& c, std::size_t t, const std::function<double(const Eigen::VectorXd&)>& objective);

// calibration.json (without the pictures)
nlohmann::ordered_json calibration_json(const Context& c, const nlohmann::ordered_json& screen_stages, const Design& d,
                                        const nlohmann::ordered_json& fit_json, const Solutions& s, double worst,
                                        const Direct& direct, long long refine_runs, long long confirm_runs);

// REPORT.md (calibration_report.cpp), without the figures
std::string report_md(const Context& c, const nlohmann::ordered_json& j, const std::string& screen_md, const Design& d,
                      const calibration::FitResult& fit, long long refine_runs, double worst);

// The figures: drawn by `pictures`, listed in `j` and shown in `md`
void add_pictures(const PictureFn& pictures, const std::filesystem::path& out_dir, const calibration::FitResult& fit,
                  nlohmann::ordered_json& j, std::string& md);

}  // namespace trench::calibration_pipeline::stages
