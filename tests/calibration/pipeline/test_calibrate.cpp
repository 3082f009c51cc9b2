// The calibration pipeline (calibration/pipeline/calibrate.hpp) with a closed-form response in place of the DEM:
// a quadratic in the [lab.soil] settings written into each point's case file, so the design, the
// case texts, the fit, the inverse solve and the verification are all checked end to end.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/lab_runs.hpp"
#include "case_io/case_reader.hpp"
#include "validation/validate.hpp"
#include "tests/calibration/pipeline/calibration_test_plans.hpp"
#include "calibration/designs.hpp"

namespace fs = std::filesystem;
using trench::calibration_pipeline::CalibrationPlan;
using trench::calibration_pipeline::PointJob;
using trench::calibration_pipeline::PointResult;
using calibration_test_plans::kFactors;
using calibration_test_plans::kScreen;

namespace {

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
double response(double rf, double mu, double g) { return 20 + 30 * rf + 8 * mu + 0.4 * g + 40 * rf * rf - 0.01 * g * g + 2 * rf * g; }

PointResult evaluate_one(const PointJob& j, std::vector<std::string>* layers) {
  toml::table t = toml::parse(j.case_text);
  const toml::table& soil = *t["lab"]["soil"].as_table();
  if (layers) layers->push_back(t["lab"]["layer"].value_or(std::string()));
  PointResult r;
  r.response = response(soil["rolling_friction"].value_or(-1.0), soil["steel_static_friction"].value_or(-1.0),
                        soil["surface_energy"].value_or(-1.0));
  r.run_dir = "runs/" + j.hash;
  return r;
}

}  // namespace

TEST_CASE("calibrate_pipeline_recovers_the_targets_of_a_closed_form_response", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors).string());
  REQUIRE(plan.factors.size() == 3);
  CHECK(trench::calibration_pipeline::plan_design(plan).rows() == 8 + 6 + 2);
  std::vector<std::string> verify_layers;
  std::vector<long long> seeds;
  int batches = 0;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    ++batches;
    for (const auto& job : jobs) {
      CHECK(job.hash.size() == 16);
      seeds.push_back(toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL));
      out.push_back(evaluate_one(job, batches == 2 ? &verify_layers : nullptr));
    }
    return out;
  });
  CHECK(batches == 2);   // the design, then the verifications
  CHECK(verify_layers == std::vector<std::string>{"surface", "deep"});
  CHECK(seeds.size() == 16 + 2);
  CHECK(seeds.front() == plan.base_seed);
  CHECK(seeds[15] == plan.base_seed + 15);        // design runs: base + i
  CHECK(seeds[16] == plan.base_seed + 1000);      // verifications: base + 1000 + t
  CHECK(seeds[17] == plan.base_seed + 1001);
  CHECK(j["fit"]["r2"].get<double>() > 1 - 1e-12);   // the quadratic is exact
  REQUIRE(j["solutions"].size() == 2);
  for (const auto& s : j["solutions"]) {
    CHECK(s["reachable_in_box"].get<bool>());
    CHECK(std::abs(s["verification_error"].get<double>()) < 1e-8);
    const auto& st = s["settings"];
    CHECK(response(st["rolling_friction"], st["steel_static_friction"], st["surface_energy"]) ==
          Approx(s["target"].get<double>()).epsilon(1e-8));
  }
  CHECK(j["bar_met"].get<bool>());
  for (const char* f : {"design.csv", "calibration.json", "parameters.toml", "REPORT.md"}) CHECK(fs::exists(d.p / "out" / f));
  // the parameter fragment is TOML with one table per layer
  const toml::table params = toml::parse_file((d.p / "out" / "parameters.toml").string());
  CHECK(params["layers"]["surface"]["surface_energy"].is<double>());
  CHECK(params["layers"]["deep"]["rolling_friction"].is<double>());
}

TEST_CASE("calibrate_reports_a_target_outside_the_box_as_unreachable", "[calibration][apps]") {
  Dir d;
  // the response is at least 28.55 in the box (all factors low): 26 cannot be hit
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "", 26.0).string());
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) out.push_back(evaluate_one(job, nullptr));
    return out;
  });
  CHECK(j["solutions"][0]["reachable_in_box"].get<bool>());
  CHECK_FALSE(j["solutions"][1]["reachable_in_box"].get<bool>());
  CHECK(j["solutions"][1]["verified"].get<double>() == Approx(28.55).epsilon(1e-6));   // the closest corner
  CHECK_FALSE(j["bar_met"].get<bool>());
}

// Runs the pipeline on the closed-form response plus effect(seed) (a "packing" effect), recording
// every run's seed and the size of every batch handed to the evaluator.
template <class Effect>
nlohmann::ordered_json run_with_packing_effect(const CalibrationPlan& plan, const fs::path& out_dir, std::vector<long long>& seeds,
                                               std::vector<std::size_t>& batch_sizes, Effect effect) {
  return trench::calibration_pipeline::run_calibration(plan, out_dir, [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    batch_sizes.push_back(jobs.size());
    for (const auto& job : jobs) {
      const long long seed = toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL);
      seeds.push_back(seed);
      PointResult r = evaluate_one(job, nullptr);
      r.response += effect(seed);
      out.push_back(r);
    }
    return out;
  });
}

TEST_CASE("calibrate_replicates_are_new_seeds_fitted_together_and_verified_by_their_mean", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "replicates = 2\n").string());
  REQUIRE(plan.replicates == 2);
  std::vector<long long> seeds;
  std::vector<std::size_t> batch_sizes;
  // a "packing" effect, zero on average over the pair
  const auto j = run_with_packing_effect(plan, d.p / "out", seeds, batch_sizes,
                                         [](long long seed) { return (seed / 10000) % 2 == 0 ? 0.5 : -0.5; });
  REQUIRE(batch_sizes == std::vector<std::size_t>{32, 4});   // 16 design runs twice; 2 targets twice
  CHECK(seeds[0] == plan.base_seed);
  CHECK(seeds[16] == plan.base_seed + 10000);                // replicate 2 of design run 1
  CHECK(seeds[32] == plan.base_seed + 1000);
  CHECK(seeds[35] == plan.base_seed + 1001 + 10000);         // replicate 2 of target 2
  CHECK(j["runs"].get<int>() == 32);
  {
    std::ifstream f(d.p / "out" / "REPORT.md");
    std::stringstream ss;
    ss << f.rdbuf();
    CHECK_THAT(ss.str(), Catch::Contains("32 DEM runs"));   // every run counted, replicates too
  }
  for (const auto& s : j["solutions"]) {
    REQUIRE(s["verified_runs"].size() == 2);
    const double a = s["verified_runs"][0], b = s["verified_runs"][1];
    CHECK(s["verified"].get<double>() == Approx(0.5 * (a + b)));
    CHECK(std::abs(a - b) == Approx(1.0).margin(1e-9));
    // the replicates' mean is the closed form at every point, so the fit is exact and so is the mean verification
    CHECK(std::abs(s["verification_error"].get<double>()) < 1e-8);
    CHECK(s["verified_sd"].get<double>() == Approx(std::sqrt(0.5)).epsilon(1e-9));
  }
  CHECK(j["fit"]["lack_of_fit_p"].is_number());   // replicates give a pure error
}

TEST_CASE("calibrate_verify_replicates_run_each_verification_more_often_with_the_same_seeds", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "replicates = 2\nverify_replicates = 5\n").string());
  REQUIRE(plan.replicates == 2);
  REQUIRE(plan.verify_replicates == 5);
  // without the key a verification runs as often as a design point
  CHECK(trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "replicates = 3\n").string()).verify_replicates == 3);
  std::vector<long long> seeds;
  std::vector<std::size_t> batch_sizes;
  // a "packing" effect growing with the replicate
  const auto j = run_with_packing_effect(plan, d.p / "out", seeds, batch_sizes,
                                         [](long long seed) { return 0.1 * static_cast<double>(seed / 10000); });
  REQUIRE(batch_sizes == std::vector<std::size_t>{32, 10});   // 16 design runs twice; 2 targets 5 times
  CHECK(seeds[32] == plan.base_seed + 1000);                   // replicate r of target t: base + 1000 + t + 10000 r
  CHECK(seeds[41] == plan.base_seed + 1001 + 40000);
  for (const auto& s : j["solutions"]) {
    REQUIRE(s["verified_runs"].size() == 5);
    double m = 0;
    for (const auto& x : s["verified_runs"]) m += x.get<double>() / 5;
    CHECK(s["verified"].get<double>() == Approx(m));
  }
  CHECK(j["verify_replicates"].get<int>() == 5);
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("each verification 5 time(s)") && Catch::Contains("(sd of 5)"));
}

TEST_CASE("calibrate_a_verification_run_that_does_not_finish_is_left_out_and_named", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "replicates = 1\nverify_replicates = 4\n").string());
  bool design_may_fail = false;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      const long long seed = toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL);
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("design", 0) == 0) design_may_fail = design_may_fail || job.may_fail;
      if (job.may_fail && seed == plan.base_seed + 1001 + 20000) {   // replicate 3 of target 2 does not settle
        r.failed = true;
        r.error = "lab: rest did not settle";
        r.response = 1e9;   // must not enter the mean
      }
      out.push_back(r);
    }
    return out;
  });
  CHECK_FALSE(design_may_fail);   // a design run that fails still stops the calibration
  REQUIRE(j["solutions"].size() == 2);
  CHECK(j["solutions"][0]["verified_runs"].size() == 4);
  CHECK(j["solutions"][0]["runs_not_finished"].empty());
  CHECK(j["solutions"][1]["verified_runs"].size() == 3);
  REQUIRE(j["solutions"][1]["runs_not_finished"].size() == 1);
  CHECK(j["solutions"][1]["runs_not_finished"][0]["error"].get<std::string>() == "lab: rest did not settle");
  CHECK(std::abs(j["solutions"][1]["verification_error"].get<double>()) < 1e-8);
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("Not finished, left out of the response surface's verification mean of") &&
                           Catch::Contains("lab: rest did not settle") && Catch::Contains("(sd of 3)"));
}

TEST_CASE("calibrate_refinement_removes_a_bias_the_fit_cannot_see", "[calibration][apps]") {
  // The "DEM" reads 0.6 higher at the solutions than at the design points (a miss of the fit that
  // only the verification measures): one bias-corrected step solves for target - 0.6 and hits.
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "refine_steps = 1\nverify_replicates = 2\n").string());
  REQUIRE(plan.refine_steps == 1);
  std::vector<long long> seeds;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      seeds.push_back(toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL));
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("design", 0) != 0) r.response += 0.6;
      out.push_back(r);
    }
    return out;
  });
  CHECK(seeds.back() == plan.base_seed + 4000 + 10 + 1 + 10000);   // refinement step 1, target 2, replicate 2
  for (long long s : seeds) CHECK((s - plan.base_seed) % 10000 < trench::validation::kLabSeedOffset);   // validate's lab seeds are apart
  for (const auto& s : j["solutions"]) {
    const double target = s["target"].get<double>();
    CHECK(s["unrefined"]["verification_error"].get<double>() == Approx(0.6 / target).epsilon(1e-6));
    REQUIRE(s["refinement"].size() == 1);
    CHECK(s["refinement"][0]["model_target"].get<double>() == Approx(target - 0.6).epsilon(1e-9));
    CHECK(std::abs(s["verification_error"].get<double>()) < 1e-6);   // the calibration is the refined solution
    CHECK(s["settings"] == s["refinement"][0]["settings"]);
  }
  CHECK(j["bar_met"].get<bool>());
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("bias-corrected refinement step(s)") && Catch::Contains("0 (response surface)"));
  std::ifstream pf(d.p / "out" / "parameters.toml");
  std::stringstream ps;
  ps << pf.rdbuf();
  CHECK_THAT(ps.str(), Catch::Contains("refinement runs"));
}

TEST_CASE("calibrate_layer_parameters_are_set_in_each_layers_runs_and_the_refinement_corrects_their_offset", "[calibration][apps]") {
  // Each layer's other calibrated values (here the soil-soil static friction, which the "DEM"
  // reads as +5 deg per unit) enter its verification and refinement runs, not the shared design:
  // the first verification misses by exactly that offset, one refinement step removes it.
  Dir d;
  std::ofstream(d.p / "fixed.toml") << "[layers.surface]\nstatic_friction = 0.2\n[layers.deep]\nstatic_friction = 0.1\n";
  const CalibrationPlan plan =
      trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "refine_steps = 1\nlayer_parameters = \"fixed.toml\"\n").string());
  REQUIRE(plan.layer_fixed.size() == 2);
  int design_with = 0, verify_without = 0;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      const toml::table t = toml::parse(job.case_text);
      const auto mu = t["lab"]["soil"]["static_friction"].value<double>();
      const bool design = job.label.rfind("design", 0) == 0;
      if (design && mu) ++design_with;
      if (!design && !mu) ++verify_without;
      PointResult r = evaluate_one(job, nullptr);
      if (mu) r.response += 5 * *mu;
      out.push_back(r);
    }
    return out;
  });
  CHECK(design_with == 0);
  CHECK(verify_without == 0);
  const double offset[] = {1.0, 0.5};
  for (std::size_t t = 0; t < 2; ++t) {
    const auto& s = j["solutions"][t];
    CHECK(s["unrefined"]["verification_error"].get<double>() == Approx(offset[t] / s["target"].get<double>()).epsilon(1e-6));
    CHECK(std::abs(s["verification_error"].get<double>()) < 1e-6);
  }
  CHECK(j["layer_parameters"]["values"]["surface"]["static_friction"].get<double>() == Approx(0.2));
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("fixed.toml") && Catch::Contains("static_friction = 0.2"));
  // the case fragment: each layer with the paper's depths, its fixed values and its calibrated ones
  const toml::table frag = toml::parse_file((d.p / "out" / "layers.toml").string());
  const toml::array* la = frag.at_path("soil_bin.layers").as_array();
  REQUIRE(la);
  REQUIRE(la->size() == 2);
  const toml::table& deep = *la->at(1).as_table();
  CHECK(deep["name"].value_or(std::string()) == "deep");
  CHECK(deep["top"].value_or(-1.0) == Approx(0.15));
  CHECK(deep["bottom"].value_or(-1.0) == Approx(0.21));
  CHECK(deep["static_friction"].value_or(-1.0) == Approx(0.1));
  CHECK(deep["surface_energy"].value_or(-1.0) == Approx(j["solutions"][1]["settings"]["surface_energy"].get<double>()));

  auto err = [&](const std::string& text) {
    std::ofstream(d.p / "fixed.toml") << text;
    try {
      trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "layer_parameters = \"fixed.toml\"\n").string());
    } catch (const trench::cases::CaseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(err("[layers.surface]\nstatic_friction = 0.2\n"), Catch::Contains("fixed.toml") && Catch::Contains("[layers.deep]"));
  CHECK_THAT(err("[layers.surface]\nsurface_energy = 2\n[layers.deep]\n"),
             Catch::Contains("layers.surface.surface_energy") && Catch::Contains("factor"));
  CHECK_THAT(err("[layers.surface]\nstatic_frictio = 0.2\n[layers.deep]\n"), Catch::Contains("static_frictio") && Catch::Contains("[lab.soil] key"));
  CHECK_THAT(err("[layers.surface]\nstatic_friction = -0.2\n[layers.deep]\n"), Catch::Contains("static_friction") && Catch::Contains(">= 0"));
  CHECK_THAT(err("[layers.topsoil]\n"), Catch::Contains("topsoil"));
  CHECK_THAT(err("x = 1\n"), Catch::Contains("[layers.<name>]"));
}

TEST_CASE("calibrate_confirmation_runs_the_pooled_solution_and_reports_its_fresh_mean", "[calibration][apps]") {
  // The "DEM" reads 0.6 high at the solutions (step 0 misses by 0.6, step 1 hits) and, in the
  // confirmation runs, 0.1 higher still. The pooled line of steps 0 and 1 (no noise: standard
  // errors unknown, slope taken as exact) has slope 1 and gives the same model target as step 1;
  // the calibration's error is the confirmation's (0.1), not step 1's (0).
  Dir d;
  const CalibrationPlan plan =
      trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "refine_steps = 1\nconfirm_replicates = 2\n").string());
  REQUIRE(plan.confirm_replicates == 2);
  std::vector<long long> seeds;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("confirm", 0) == 0) {
        r.response += 0.6 + 0.1;
        seeds.push_back(toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL));
      } else if (job.label.rfind("design", 0) != 0) r.response += 0.6;
      out.push_back(r);
    }
    return out;
  });
  REQUIRE(seeds.size() == 4);
  CHECK(seeds.back() == plan.base_seed + 5000 + 1 + 10000);   // target 2, replicate 2
  for (long long s : seeds) CHECK((s - plan.base_seed) % 10000 < trench::validation::kLabSeedOffset);
  for (const auto& s : j["solutions"]) {
    const double target = s["target"].get<double>();
    REQUIRE(s.contains("confirmation"));
    CHECK(s["confirmation"]["model_target"].get<double>() == Approx(target - 0.6).epsilon(1e-9));
    CHECK_THAT(s["confirmation"]["rule"].get<std::string>(), Catch::Contains("pooled: the line of this layer's 2 steps"));
    CHECK(s["verification_error"].get<double>() == Approx(0.1 / target).epsilon(1e-6));
    CHECK(s["predicted"].get<double>() == Approx(target - 0.6).epsilon(1e-6));
    CHECK(s["settings"] == s["confirmation"]["settings"]);
  }
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("every step above enters one pooled solution"));
}

TEST_CASE("calibrate_refinement_fits_a_line_when_the_dem_responds_more_strongly_than_the_fit", "[calibration][apps]") {
  // Away from the design the "DEM" responds twice as strongly as the fit: g = 32 + 2 (f - 32). The
  // bias correction alone would swing between the two sides (30 -> 28, then 32, then 28 ...); the
  // second step's line through the first two steps has slope 2 and hits the target.
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "refine_steps = 2\n").string());
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("design", 0) != 0) r.response = 32 + 2 * (r.response - 32);
      out.push_back(r);
    }
    return out;
  });
  for (const auto& s : j["solutions"]) {
    const double target = s["target"].get<double>();
    const double first = 32 + 2 * (target - 32);
    CHECK(s["unrefined"]["verified"].get<double>() == Approx(first).epsilon(1e-6));
    REQUIRE(s["refinement"].size() == 2);
    CHECK(s["refinement"][0]["rule"].get<std::string>() == "bias correction");
    CHECK(s["refinement"][0]["verified"].get<double>() == Approx(32 + 2 * (2 * target - first - 32)).epsilon(1e-6));
    CHECK_THAT(s["refinement"][1]["rule"].get<std::string>(), Catch::Contains("line through 2 steps"));
    CHECK(std::abs(s["verification_error"].get<double>()) < 1e-6);
  }
}

TEST_CASE("calibrate_same_point_same_hash_different_point_different_hash", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors).string());
  const std::string a = trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10});
  CHECK(a == trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10}));
  CHECK(a != trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10.5}));
  CHECK(a != trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10}, "deep"));
  CHECK(a != trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10}, "", 7));
  const toml::table t = toml::parse(trench::calibration_pipeline::point_case_text(plan, {0.2, 0.4, 10}, "", 7));
  CHECK(t["lab"]["seed"].value_or(0) == 7);
}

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

TEST_CASE("calibrate_direct_route_reaches_the_targets_and_is_compared_with_the_response_surface", "[calibration][apps]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan(kFactors, "[calibration.direct]\nmax_evaluations = 16\nreplicates = 1\ntolerance = 0.01\n").string());
  REQUIRE(plan.direct);
  std::vector<long long> seeds;
  std::vector<std::size_t> batch_sizes;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    batch_sizes.push_back(jobs.size());
    for (const auto& job : jobs) {
      seeds.push_back(toml::parse(job.case_text)["lab"]["seed"].value_or(-1LL));
      out.push_back(evaluate_one(job, nullptr));
    }
    return out;
  });
  REQUIRE(j.contains("direct"));
  const auto& dj = j["direct"];
  REQUIRE(dj["solutions"].size() == 2);
  long long runs = 0;
  for (const auto& s : dj["solutions"]) {
    CHECK(s["stop"].get<std::string>() == "stop value reached");
    CHECK(s["evaluations"].get<long long>() <= 16);
    CHECK(std::abs(s["verification_error"].get<double>()) <= 0.01);
    const auto& st = s["settings"];
    CHECK(response(st["rolling_friction"], st["steel_static_friction"], st["surface_energy"]) ==
          Approx(s["verified"].get<double>()).epsilon(1e-12));   // verified at the settings it reports
    runs += s["dem_runs"].get<long long>();
  }
  CHECK(dj["dem_runs"].get<long long>() == runs);
  // design (16) + verification (2) batches, then per target one batch per evaluation and one verification
  CHECK(batch_sizes.size() == 2 + static_cast<std::size_t>(runs));
  CHECK(seeds[18] == plan.base_seed + 2000);   // first evaluation of the first target: the box centre
  const long long e1 = dj["solutions"][0]["evaluations"].get<long long>();
  CHECK(seeds[18 + static_cast<std::size_t>(e1)] == plan.base_seed + 3000);       // its verification
  CHECK(seeds[18 + static_cast<std::size_t>(e1) + 1] == plan.base_seed + 2100);   // second target, first evaluation
  REQUIRE(j["routes"].size() == 2);
  CHECK(j["routes"][0]["dem_runs"].get<long long>() == 18);
  CHECK(j["routes"][1]["dem_runs"].get<long long>() == runs);
  CHECK(fs::exists(d.p / "out" / "direct.csv"));
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("The two routes"));
  // a budget below BOBYQA's start set is refused, naming the key
  CHECK_THROWS_WITH(trench::calibration_pipeline::load_calibration_plan(d.plan(kFactors, "[calibration.direct]\nmax_evaluations = 5\n").string()),
                    Catch::Contains("max_evaluations"));
}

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


TEST_CASE("calibrate_screen_finds_the_factors_that_matter_and_the_ascent_climbs_toward_the_targets", "[calibration][apps]") {
  // In the screen and on the path the "DEM" is first-order and does not read the restitution:
  // 20 + 30 rf + 8 mu + 0.4 g, plus in the screen a scatter along the last dummy column (so the
  // dummies give an error, orthogonal to every candidate).
  // The screen must find X3, X5, X7 and not X1; the targets' mean (35) lies above the screen's
  // (33.2), so the path climbs, X3 leading (the largest coefficient), +2.27 a step: the deep
  // target (40) is best met 3 steps up, the surface one (30) at the centre.
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(std::string(kFactors) + kScreen, "", 40.0).string());
  REQUIRE(plan.screen);
  REQUIRE(plan.ascent);
  const Eigen::MatrixXd pb = calibration::plackett_burman(12);
  int n = 0;
  std::vector<std::string> labels;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      labels.push_back(job.label);
      PointResult r = evaluate_one(job, nullptr);
      if (job.label.rfind("screen", 0) == 0 || job.label.rfind("ascent", 0) == 0) {
        const toml::table t = toml::parse(job.case_text);
        const toml::table& soil = *t["lab"]["soil"].as_table();
        r.response = 20 + 30 * soil["rolling_friction"].value_or(0.0) + 8 * soil["steel_static_friction"].value_or(0.0) +
                     0.4 * soil["surface_energy"].value_or(0.0);
        if (job.label.rfind("screen", 0) == 0) r.response += 0.05 * pb(std::stoi(job.label.substr(7)) - 1, 10);   // along the last dummy
        ++n;
      }
      out.push_back(r);
    }
    return out;
  });
  CHECK(labels.front() == "screen 1");
  REQUIRE(j.contains("screen"));
  const auto& sc = j["screen"];
  CHECK(sc["dem_runs"].get<int>() == 12);
  CHECK(sc["df"].get<int>() == 7);   // 11 columns - 4 candidates
  CHECK(sc["significant"].get<std::vector<std::string>>() == std::vector<std::string>{"X3", "X5", "X7"});
  CHECK(sc["factors"][2]["effect"].get<double>() == Approx(1.6).margin(0.1));   // 8 x (0.5 - 0.3)
  CHECK(sc["response_surface_not_significant"].empty());
  CHECK(sc["significant_not_in_response_surface"].empty());
  const auto& as = j["ascent"];
  CHECK(as["direction"].get<std::string>() == "ascent");
  CHECK(as["lead"].get<std::string>() == "X3");
  REQUIRE(as["steps"].size() == 5);
  CHECK(as["steps"][1]["mean"].get<double>() - as["steps"][0]["mean"].get<double>() == Approx(2.27).margin(0.1));
  CHECK(as["best_step_per_target"]["deep"].get<int>() == 3);
  CHECK(as["best_step_per_target"]["surface"].get<int>() == 0);
  // the restitution stays at the screen's centre on the path (not significant)
  for (const auto& st : as["steps"]) CHECK(st["settings"]["restitution"].get<double>() == Approx(0.5));
  CHECK(fs::exists(d.p / "out" / "screen.csv"));
  CHECK(fs::exists(d.p / "out" / "ascent.csv"));
  std::ifstream f(d.p / "out" / "REPORT.md");
  std::stringstream ss;
  ss << f.rdbuf();
  CHECK_THAT(ss.str(), Catch::Contains("## Screen: Plackett–Burman (12 runs × 1)") && Catch::Contains("Path of steepest ascent") &&
                           Catch::Contains("are the screen's significant ones"));
}

TEST_CASE("calibrate_ascent_climbs_on_the_factors_the_plan_names", "[calibration][apps]") {
  // factors = ["X3", "X7"]: X5 (significant) stays at the screen's centre on the path
  Dir d;
  std::string screen = kScreen;
  screen.replace(screen.find("lead_step = 0.5\n"), 16, "lead_step = 0.5\nfactors = [\"X3\", \"X7\"]\n");
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(d.plan(std::string(kFactors) + screen, "", 40.0).string());
  REQUIRE(plan.ascent_factors == std::vector<std::string>{"X3", "X7"});
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) {
      PointResult r = evaluate_one(job, nullptr);
      const toml::table t = toml::parse(job.case_text);
      const toml::table& soil = *t["lab"]["soil"].as_table();
      if (job.label.rfind("screen", 0) == 0 || job.label.rfind("ascent", 0) == 0)
        r.response = 20 + 30 * soil["rolling_friction"].value_or(0.0) + 8 * soil["steel_static_friction"].value_or(0.0) +
                     0.4 * soil["surface_energy"].value_or(0.0) + (job.label.rfind("screen", 0) == 0 ? 0.01 * (job.hash[0] % 7) : 0.0);
      out.push_back(r);
    }
    return out;
  });
  const auto& as = j["ascent"];
  CHECK(as["factors"].get<std::vector<std::string>>() == std::vector<std::string>{"X3", "X7"});
  CHECK(as["factors_from"].get<std::string>() == "the plan");
  for (const auto& st : as["steps"]) CHECK(st["settings"]["steel_static_friction"].get<double>() == Approx(0.4));
  CHECK(as["steps"][2]["settings"]["surface_energy"].get<double>() > as["steps"][0]["settings"]["surface_energy"].get<double>());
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

TEST_CASE("calibrate_cache_keeps_a_verification_replicate_that_did_not_finish", "[calibrate]") {
  Dir d;
  const fs::path out = d.p / "out";
  CalibrationPlan plan;
  plan.response = "angle_deg";
  const std::vector<PointJob> jobs = {{"design 1", "a = 1\n", "h_design", false},
                                      {"verify surface.2", "a = 2\n", "h_verify", true},
                                      {"verify deep.1", "a = 3\n", "h_done", true}};
  // one finished run in the cache
  const fs::path done = trench::calibration_pipeline::prepare_run_dir(jobs[2], out);
  fs::create_directories(done / "out");
  std::ofstream(done / "out" / "summary.json") << "{\"angle_deg\": 27.5}";
  // the verification replicate fails: its log's error line is kept beside it
  const fs::path vdir = trench::calibration_pipeline::prepare_run_dir(jobs[1], out);
  CHECK(fs::exists(vdir / "case.toml"));
  std::ofstream(vdir / "log.txt") << "lab: filling\nerror: lab: fill did not settle after 400000 steps\n";
  PointResult r;
  REQUIRE(trench::calibration_pipeline::mark_not_finished(jobs[1], r, vdir));
  CHECK(r.failed);
  CHECK(r.error == "lab: fill did not settle after 400000 steps");
  REQUIRE(fs::exists(vdir / trench::calibration_pipeline::kNotFinished));
  // a design run may not fail: nothing is marked (the calibration stops on it)
  const fs::path ddir = trench::calibration_pipeline::prepare_run_dir(jobs[0], out);
  PointResult rd;
  CHECK_FALSE(trench::calibration_pipeline::mark_not_finished(jobs[0], rd, ddir));
  CHECK_FALSE(fs::exists(ddir / trench::calibration_pipeline::kNotFinished));
  // on resume: the finished run is read, the failed replicate is not re-run (failed, with its
  // error), the design run without a summary is run again
  std::vector<PointResult> res(jobs.size());
  const auto todo = trench::calibration_pipeline::resolve_cached(jobs, plan, out, res);
  REQUIRE(todo.size() == 1);
  CHECK(todo[0] == 0);
  CHECK(res[2].cached);
  CHECK(res[2].response == Approx(27.5));
  CHECK(res[1].cached);
  CHECK(res[1].failed);
  CHECK(res[1].error == "lab: fill did not settle after 400000 steps");
  CHECK(res[1].run_dir == "runs/h_verify");
  // a run folder made afresh loses the mark (and any output): that run is run again
  trench::calibration_pipeline::prepare_run_dir(jobs[1], out);
  CHECK_FALSE(fs::exists(vdir / trench::calibration_pipeline::kNotFinished));
  std::vector<PointResult> res2(jobs.size());
  CHECK(trench::calibration_pipeline::resolve_cached(jobs, plan, out, res2).size() == 2);
}
