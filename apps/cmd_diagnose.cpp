#include "apps/cmd_diagnose.hpp"

#include <cstdio>
#include <memory>

#include "apps/cmd_scene.hpp"   // exit_code()
#include "apps/cmd_trench.hpp"
#include "apps/diagnose_pictures.hpp"
#include "diagnosis/recording.hpp"

namespace trench::apps {

int run_diagnose(const DiagnoseOptions& o) {
  jobs::DiagnoseHooks hooks;
  hooks.new_job = new_trench_job;
  hooks.pictures_md = [](const std::filesystem::path& dir, const diagnosis::Recording& rec, const diagnosis::Diagnosis& d, bool draw) {
    DiagnosisPictures pics;
    if (draw) pics = draw_diagnosis_pictures(dir, rec, d);
    else pics.skipped = "--no-pictures";
    if (!pics.skipped.empty()) std::fprintf(stderr, "diagnose: pictures: %s\n", pics.skipped.c_str());
    return diagnosis_pictures_md(pics);
  };
  return jobs::run_diagnose(o, hooks);
}

void register_diagnose(CLI::App& app) {
  auto o = std::make_shared<DiagnoseOptions>();
  auto* sub = app.add_subcommand("diagnose",
                                 "Locate where a simulation and a recording differ, name the missing physics, fit it "
                                 "(writes OUT/diagnosis.json, OUT/REPORT.md)");
  sub->add_option("--case", o->case_path, "base trench case (TOML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--recording", o->recording_dir, "recording folder (recording.toml, force.csv, profiles.csv; or a scalar recording: recording.toml with [scalars])")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--out", o->out_dir, "output folder (committed when complete)")->required();
  sub->add_option("--effects", o->effects, "candidate effects to consider (default: all registered)")->delimiter(',');
  sub->add_option("--threads", o->threads, "override [soil_bin] threads")->check(CLI::Range(1, 256));
  sub->add_option("--max-rounds", o->max_rounds, "rounds of screening and fitting")->check(CLI::Range(1, 10));
  sub->add_option("--replicates", o->replicates,
                  "scalar recordings: realizations of the base model, the base run included (K - 1 replicate bins of seeds "
                  "base + 500, 1500, ...); K >= 3 compares the recording with their mean, against its standard error")
      ->check(CLI::Range(2, 64));
  sub->add_option("--ensemble", o->ensemble,
                  "recordings with a trace: every simulation is the mean of K runs on K bins (seeds base, base + 500, "
                  "1500, ...), and the noise comes from the base runs' spread (K times the cost; default 1)")
      ->check(CLI::Range(1, 16));
  sub->add_flag("!--no-replicate", o->replicate,
                "estimate the noise from the base residual itself instead of from a replicate of the base model on a "
                "bin of another seed (saves a bin and a run; the residual's own estimate is poor for DEM drafts)");
  sub->add_flag("!--no-pictures", o->pictures, "do not draw draft.png, draft_residual.png, profile.png, profile_residual.png");
  sub->callback([o] {
    if (o->pictures && !diagnosis::is_scalar_recording(o->recording_dir)) diagnose_reexec_under_xvfb_if_needed();
    exit_code() = run_diagnose(*o);
  });
}

}  // namespace trench::apps
