#pragma once
// The job behind `trench-simulation synthesize --case BASE.toml [--effect NAME:param=value,...]... --seed S
//  [--noise-force N] [--noise-profile MM] --out DIR [--reveal FILE] [--threads T] [--keep-run D]`
//
// A synthetic RECORDING (diagnosis/recording.hpp) for testing the mismatch diagnosis (issue #7):
//  1. BASE.toml is read as for `run`; its own [[effects]] stay (they are part of the base model).
//  2. The soil bin is built afresh with seed = base seed + 1000 + S (a different bed than the
//     base case's; a [trench] soil_bin_file of the base is not used).
//  3. The --effect list (diagnosis/effects.hpp: NAME or NAME:param=value,param=value) is added
//     after the base's effects, and the trench is run exactly as `run` runs it
//     (jobs::run_trench_job), without pictures, into a temporary folder (removed afterwards, or
//     kept as D with --keep-run).
//  4. The run becomes a recording (diagnosis::recording_from_trench): conditions (depth, the
//     base's NOMINAL speed, bin length, data zone, stations), force samples (x, t, draft, vertical
//     force, tractor speed) and the station profiles after the run.
//  5. Gaussian noise, sd N newtons on fx and fz and MM millimetres on profile z, from
//     std::mt19937_64(S) by Box-Muller on 53-bit uniforms (diagnosis::add_measurement_noise).
//  6. The recording is written to DIR (diagnosis::write_recording: temporary sibling, renamed).
//     Nothing in DIR names the effects: the recording is named "synthetic recording <hash>",
//     the hash (FNV-1a) of the base case text, the effects, the seed and the noise.
//  7. --reveal FILE writes the truth as JSON (base case, base and added effects with every
//     parameter and what each changed, seeds, noise, the run's headline results); FILE must not
//     lie inside DIR.
#include <cstdint>
#include <string>
#include <vector>

#include "coupling/job/trench_job.hpp"

namespace trench::jobs {

struct SynthesizeOptions {
  std::string case_path;
  std::vector<std::string> effects;   // NAME:param=value,...
  double noise_force = 0;             // N, sd
  double noise_profile_mm = 0;        // mm, sd
  std::uint64_t seed = 0;
  std::string out_dir;
  std::string reveal;                 // empty: none
  int threads = 0;                    // > 0 overrides [soil_bin] threads
  std::string keep_run;               // empty: the run folder is removed
};

// `job` is the command's job template (its default mesh and pictures; apps::new_trench_job()):
// the case, the seed, the effects and the folder are set here, pictures off. Returns 0 on
// success; throws on errors (bad effect, reveal inside DIR, a failed run).
int run_synthesize_job(const SynthesizeOptions& o, TrenchJob job);

}  // namespace trench::jobs
