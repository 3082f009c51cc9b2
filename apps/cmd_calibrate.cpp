#include "apps/cmd_calibrate.hpp"

#include <cstdio>
#include <filesystem>

#include "apps/calibration_pictures.hpp"
#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/lab_runs.hpp"
#include "calibration/pipeline/mpi_runs.hpp"
#include "runs/child_runs.hpp"
#include "apps/xvfb_reexec.hpp"
#include "viz_offscreen/display.hpp"
#include "apps/cmd_lab.hpp"


namespace trench::apps {

int& exit_code();

using namespace calibration_pipeline;

namespace {

namespace fs = std::filesystem;

// The first line and the summary of a calibration, the same on one machine and under MPI.
void print_start(const std::string& plan_path, const CalibrationPlan& plan, const fs::path& out, const std::string& how) {
  const long long points = plan_design(plan).rows();
  std::fprintf(stderr, "calibrate: %s: %s design over %zu factors, %lld points x %d replicate(s) = %lld runs, %s; cache %s\n",
               plan_path.c_str(), plan.design.c_str(), plan.factors.size(), points, plan.replicates,
               points * plan.replicates, how.c_str(), (out / "runs").c_str());
}

void print_summary(const nlohmann::ordered_json& j, const std::string& out_dir) {
  const bool envelope = j.value("mode", std::string()) == "envelope";
  for (const auto& s : j["solutions"]) {
    if (envelope) {
      // an envelope: the DEM's line through its verified strengths, and the worst stress's miss
      std::fprintf(stderr, "calibrate: %s: settings %s, DEM envelope c = %.4g kPa, phi = %.4g deg, worst stress %+.2f %%\n",
                   s["layer"].get<std::string>().c_str(), s["settings"].dump().c_str(),
                   s["verified_line"]["cohesion_kPa"].get<double>(), s["verified_line"]["friction_angle_deg"].get<double>(),
                   100 * s["verification_error"].get<double>());
      continue;
    }
    std::fprintf(stderr, "calibrate: %s: target %.6g, settings %s, predicted %.6g, DEM %.6g (%+.2f %%)\n",
                 s["layer"].get<std::string>().c_str(), s["target"].get<double>(), s["settings"].dump().c_str(),
                 s["predicted"].get<double>(), s["verified"].get<double>(), 100 * s["verification_error"].get<double>());
  }
  std::fprintf(stderr, "calibrate: worst verification error %.2f %% (bar %.0f %%: %s); wrote %s\n",
               100 * j["worst_verification_error"].get<double>(), 100 * j.value("bar", 0.03),
               j["bar_met"].get<bool>() ? "met" : "missed", out_dir.c_str());
}

}  // namespace

int run_calibrate(const std::string& plan_path, const std::string& out_dir, int workers, bool pictures) {
  const CalibrationPlan plan = load_calibration_plan(plan_path);
  const int w = workers > 0 ? workers : plan.workers;
  const fs::path out(out_dir);
  fs::create_directories(out / "runs");
  const PictureFn pics = pictures ? PictureFn(draw_calibration_pictures) : PictureFn();
  const int mpi_rc = run_calibration_under_mpi(
      plan, out, pics,
      [](const std::string& test, const std::string& case_path, const std::string& out_dir) {
        return test == "aor" ? run_lab_aor(case_path, out_dir, 1, false) : run_lab_shear(case_path, out_dir, 1, false);
      },
      [&](const std::string& how) { print_start(plan_path, plan, out, how); },
      [&](const nlohmann::ordered_json& j) { print_summary(j, out_dir); });
  if (mpi_rc >= 0) return mpi_rc;
  print_start(plan_path, plan, out, std::to_string(w) + " at once");
  print_summary(run_calibration(plan, out, [&](const std::vector<PointJob>& jobs) { return run_lab_jobs(jobs, plan, out, w, runs::self_exe()); },
                                pics),
                out_dir);
  return 0;
}

void register_calibrate(CLI::App& app) {
  auto* sub = app.add_subcommand("calibrate", "Calibration pipeline: a response-surface design of DEM lab tests, a quadratic "
                                               "fit, an inverse solve per layer target, DEM verification (cached, resumable)");
  auto* plan = new std::string;
  auto* out = new std::string("out/calibration");
  auto* workers = new int(0);
  auto* pictures = new bool(true);
  sub->add_option("--plan", *plan, "calibration plan (TOML: [calibration], factors, targets)")->required()->check(CLI::ExistingFile);
  sub->add_flag("--no-pictures{false}", *pictures, "skip the report's PNGs (no X display needed; without one the command re-runs "
                                                   "itself under xvfb-run -a when installed)");
  sub->add_option("--out", *out, "output folder (its runs/ is the cache)");
  sub->add_option("--workers", *workers, "DEM runs at once (overrides the plan)")->check(CLI::Range(1, 256));
  sub->callback([=] {
    const bool mpi = launched_by_mpirun();
    if (*pictures && !mpi) {   // under mpirun a re-run would leave the MPI job: rank 0 then says why they were skipped
      std::string why;
      if (!viz::display_available(&why)) {
        std::string why_not;
        reexec_under_xvfb("calibrate", why, why_not);   // returns only when it could not re-run
        std::fprintf(stderr, "calibrate: no X display (%s; %s): the PNGs will be skipped\n", why.c_str(), why_not.c_str());
      }
    }
    exit_code() = run_calibrate(*plan, *out, *workers, *pictures);
  });
}

}  // namespace trench::apps
