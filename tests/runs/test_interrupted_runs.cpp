// An interrupted `calibrate` or `validate` never leaves a half-written run in its cache (issue
// #23): the pipelines' own runners (calibration/pipeline/lab_runs.hpp, validation/run_validation.hpp)
// with a stand-in for this executable, a script that is killed half-way through its output the
// first time. The command fails naming the interrupted run; the next one neither reuses nor
// reports it (no "did not finish"), runs it again, and only then takes it from the cache.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "calibration/pipeline/lab_runs.hpp"
#include "runs/run_cache.hpp"
#include "validation/run_validation.hpp"

namespace fs = std::filesystem;

namespace {

struct Stub {
  fs::path root, exe, kill_flag;
  Stub() {
    root = fs::temp_directory_path() / ("trench_interrupted_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    exe = root / "child.sh";
    kill_flag = root / "kill";
    // `child.sh lab TEST --case FILE --out DIR ...`: the output is written into a temporary
    // sibling of DIR and renamed into place, as runs/run_output.hpp does
    std::ofstream(exe) << "#!/bin/sh\nout=\"$6\"; tmp=\"$(dirname \"$out\")/.out.partial-$$\"\nmkdir -p \"$tmp\"\n"
                          "echo 'lab: filling'\n"
                          "if [ -e '" << kill_flag.string() << "' ]; then printf '{\"angle_deg\": 2' > \"$tmp/summary.json\"; kill -KILL $$; fi\n"
                          "printf '{\"angle_deg\": 27.5, \"wall_seconds\": 1}' > \"$tmp/summary.json\"\nmv \"$tmp\" \"$out\"\n";
    fs::permissions(exe, fs::perms::owner_all);
    std::ofstream(kill_flag) << "";
  }
  ~Stub() { fs::remove_all(root); }
  void stop_killing() const { fs::remove(kill_flag); }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("calibrate_an_interrupted_lab_run_is_recomputed_not_reported", "[calibration][runs][issue23]") {
  using namespace trench::calibration_pipeline;
  Stub s;
  const fs::path out = s.root / "cal";
  CalibrationPlan plan;
  plan.test = "aor";
  plan.response = "angle_deg";
  const std::vector<PointJob> jobs = {{"verify surface.2", "[lab]\nseed = 1\n", "h_verify", true}};   // a run that may fail
  const std::string e = error_of([&] { run_lab_jobs(jobs, plan, out, 1, s.exe); });
  CHECK_THAT(e, Catch::Contains("1 DEM run(s) failed") && Catch::Contains("verify surface.2 (interrupted"));
  CHECK_FALSE(fs::exists(out / "runs" / "h_verify" / kNotFinished));   // not recorded as "did not finish"
  CHECK_FALSE(fs::exists(out / "runs" / "h_verify" / "out"));

  s.stop_killing();
  std::vector<PointResult> res = run_lab_jobs(jobs, plan, out, 1, s.exe);
  CHECK_FALSE(res[0].cached);   // recomputed
  CHECK_FALSE(res[0].failed);
  CHECK(res[0].response == Approx(27.5));
  res = run_lab_jobs(jobs, plan, out, 1, s.exe);
  CHECK(res[0].cached);
  CHECK(res[0].response == Approx(27.5));
}

TEST_CASE("validate_an_interrupted_lab_run_is_recomputed_not_reported", "[validate][runs][issue23]") {
  using namespace trench::validation;
  Stub s;
  const fs::path out = s.root / "val";
  ValidationRunList list;
  ValidationRun r;
  r.label = "angle of repose, surface";
  r.name = "aor-surface";
  r.text = "[lab]\nseed = 1\n";
  r.args_head = {"lab", "aor"};
  r.may_fail = true;
  list.runs = {r};
  double wall = 0;
  const std::string e = error_of([&] { run_validation_runs(list, out, 1, s.exe, "plan.toml", wall); });
  CHECK_THAT(e, Catch::Contains("1 DEM run(s) failed") && Catch::Contains("angle of repose, surface (interrupted"));
  const fs::path dir = validation_run_dir(out, r);
  CHECK_FALSE(fs::exists(dir / trench::runs::kNotFinished));
  CHECK_FALSE(fs::exists(dir / "out"));

  s.stop_killing();
  std::vector<ValidationRunResult> res = run_validation_runs(list, out, 1, s.exe, "plan.toml", wall);
  CHECK_FALSE(res[0].cached);
  CHECK(res[0].error.empty());   // not left out of its mean as "did not finish"
  CHECK(res[0].summary.at("angle_deg").get<double>() == Approx(27.5));
  res = run_validation_runs(list, out, 1, s.exe, "plan.toml", wall);
  CHECK(res[0].cached);
}
