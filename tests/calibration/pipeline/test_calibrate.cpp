// The calibration pipeline (calibration/pipeline/calibrate.hpp) with a closed-form response in place of the DEM:
// a quadratic in the [lab.soil] settings written into each point's case file, so the design, the
// case texts, the fit, the inverse solve and the verification are all checked end to end
// (run_calibration.cpp: replicates, verification, refinement, layer parameters, confirmation).
// The direct route, screen and ascent: test_calibrate_stages.cpp; plan errors:
// test_calibrate_plan.cpp; the report: test_calibration_report.cpp; the cache: test_lab_runs.cpp.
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
