// The calibrate pipeline's run cache (calibration/pipeline/lab_runs.hpp): a point's hash, and a
// verification replicate that did not finish (split from test_calibrate.cpp, issue #22).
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
