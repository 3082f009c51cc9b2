#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "coupling/job/diagnose_job.hpp"

namespace trench::apps {
// `trench-simulation diagnose --case BASE.toml --recording DIR --out OUT [--effects a,b,...]
// [--threads N] [--max-rounds K]`: coupling/job/diagnose_job.hpp, with the pictures of
// apps/diagnose_pictures.hpp.
void register_diagnose(CLI::App& app);

using jobs::DiagnoseOptions;
using jobs::kReplicateSeedOffset;
using jobs::replicate_seed_offset;
int run_diagnose(const DiagnoseOptions& o);
}  // namespace trench::apps
