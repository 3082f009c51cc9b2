#pragma once
// The mismatch diagnosis of issue #7 (diagnosis/diagnose.hpp) with the trench job
// (coupling/job/trench_job.hpp) as the simulator, behind
// `trench-simulation diagnose --case BASE.toml --recording DIR --out OUT [--effects a,b,...]
// [--threads N] [--max-rounds K]`: the mismatch diagnosis of issue #7 (diagnosis/diagnose.hpp)
// with the trench run as the simulator. The base case's soil bin is built once (or taken from its
// soil_bin_file) and saved in OUT/soil_bin.bin; every candidate simulation loads it, so the
// differences between runs come from the effects. Writes OUT/diagnosis.json, OUT/REPORT.md,
// OUT/fit.csv (recording, base and fitted model along travel and across the stations), the PNGs of
// apps/diagnose_pictures.hpp, drawn through DiagnoseHooks (unless --no-pictures; skipped, with the reason in REPORT.md, without
// an X display) and each
// simulation's run folder under OUT/runs/. Unless --no-replicate, a second bin of seed
// base + kReplicateSeedOffset (OUT/soil_bin_replicate.bin; synthesize uses base + 1000 + S, so
// the two never share a seed) carries one more run of the base model: the difference of the two
// realizations is the null against which mismatches are judged (DiagnosisOptions::replicate).
// For a scalar recording --replicates K runs the base model on K - 1 replicate bins (seeds base +
// replicate_seed_offset(j)) and compares the recording with the mean of the K realizations
// (diagnosis/scalars.hpp).
//
// diagnose has no run cache: every simulation's run folder is written inside OUT's temporary
// folder (runs/run_output.hpp), so an interrupted diagnose leaves no run that a later one reuses.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "coupling/job/trench_job.hpp"
#include "diagnosis/diagnose.hpp"
#include "diagnosis/recording.hpp"

namespace trench::jobs {

struct DiagnoseOptions {
  std::string case_path, recording_dir, out_dir;
  std::vector<std::string> effects;   // candidates to consider (empty: every registered effect)
  int threads = 0;
  int max_rounds = 4;
  bool replicate = true;
  int replicates = 2;                 // scalar recordings: K realizations of the base model (>= 2)
  int ensemble = 1;                   // trace recordings: runs per simulation, on as many bins (>= 1)
  bool pictures = true;               // trace recordings: draft.png, draft_residual.png, profile.png, profile_residual.png
};
constexpr unsigned kReplicateSeedOffset = 500;
// Replicate j's bin seed offset (j >= 1): 500, 1500, 2500, ... The validation's trench bins (base +
// 1000 r) never share one; synthesize's (base + 1000 + S) only for S = 500, 1500, ...
constexpr unsigned replicate_seed_offset(int j) { return kReplicateSeedOffset + 1000u * static_cast<unsigned>(j - 1); }

// What the command supplies: a trench job with its defaults (the default shovel), and the
// pictures of a diagnosis with a trace drawn into `dir` (draw = false: --no-pictures), returned as
// REPORT.md's section.
struct DiagnoseHooks {
  std::function<TrenchJob()> new_job;
  std::function<std::string(const std::filesystem::path& dir, const diagnosis::Recording& rec, const diagnosis::Diagnosis& d,
                            bool draw)>
      pictures_md;
};
int run_diagnose(const DiagnoseOptions& o, const DiagnoseHooks& hooks);

}  // namespace trench::jobs
