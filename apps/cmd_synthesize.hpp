#pragma once
// `trench-simulation synthesize --case BASE.toml [--effect NAME:param=value,...]... --seed S
//  [--noise-force N] [--noise-profile MM] --out DIR [--reveal FILE] [--threads T] [--keep-run D]`:
// a synthetic recording for testing the mismatch diagnosis; the job and what it writes are
// coupling/job/synthesize_job.hpp.
#include <CLI/CLI.hpp>

#include "coupling/job/synthesize_job.hpp"

namespace trench::apps {

using jobs::SynthesizeOptions;
// jobs::run_synthesize_job with this command's job template (new_trench_job()).
int run_synthesize(const SynthesizeOptions& o);
void register_synthesize(CLI::App& app);

}  // namespace trench::apps
