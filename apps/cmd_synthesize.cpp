#include "apps/cmd_synthesize.hpp"

#include "apps/cmd_scene.hpp"   // exit_code()
#include "apps/cmd_trench.hpp"
#include "diagnosis/effects.hpp"

namespace trench::apps {

int run_synthesize(const SynthesizeOptions& o) { return jobs::run_synthesize_job(o, new_trench_job()); }

void register_synthesize(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "synthesize",
      "Synthetic recording for the mismatch diagnosis: the base case on a bin of another seed (base + 1000 + S), with "
      "effects switched on and measurement noise; nothing in DIR names the effects (--reveal writes the truth elsewhere)");
  auto* o = new SynthesizeOptions;
  sub->add_option("--case", o->case_path, "base trench case (TOML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--effect", o->effects,
                  "an effect, NAME or NAME:param=value,param=value (repeatable); effects: " + diagnosis::effect_names());
  sub->add_option("--noise-force", o->noise_force, "sd of the force noise on fx and fz, N (default 0)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--noise-profile", o->noise_profile_mm, "sd of the profile noise on z, mm (default 0)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", o->seed, "seed S: the bin's seed is base + 1000 + S, the noise's is S")->required();
  sub->add_option("--out", o->out_dir, "recording folder (written complete or not at all)")->required();
  sub->add_option("--reveal", o->reveal, "write the truth (effects, parameters, seeds, noise) as JSON to this file, "
                                         "outside --out");
  sub->add_option("--threads", o->threads, "override [soil_bin] threads")->check(CLI::Range(1, 256));
  sub->add_option("--keep-run", o->keep_run, "keep the trench run's folder (summary.json, force.csv, ...) here");
  sub->callback([o] { exit_code() = run_synthesize(*o); });
}

}  // namespace trench::apps
