#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace trench::apps {
// `trench-simulation diagnose --case BASE.toml --recording DIR --out OUT [--effects a,b,...]
// [--threads N] [--max-rounds K]`: the mismatch diagnosis of issue #7 (diagnosis/diagnose.hpp)
// with the trench run as the simulator. The base case's soil bin is built once (or taken from its
// soil_bin_file) and saved in OUT/soil_bin.bin; every candidate simulation loads it, so the
// differences between runs come from the effects. Writes OUT/diagnosis.json, OUT/REPORT.md,
// OUT/fit.csv (recording, base and fitted model along travel and across the stations), the PNGs of
// apps/diagnose_pictures.hpp (unless --no-pictures; skipped, with the reason in REPORT.md, without
// an X display) and each
// simulation's run folder under OUT/runs/. Unless --no-replicate, a second bin of seed
// base + kReplicateSeedOffset (OUT/soil_bin_replicate.bin; synthesize uses base + 1000 + S, so
// the two never share a seed) carries one more run of the base model: the difference of the two
// realizations is the null against which mismatches are judged (DiagnosisOptions::replicate).
// For a scalar recording --replicates K runs the base model on K - 1 replicate bins (seeds base +
// replicate_seed_offset(j)) and compares the recording with the mean of the K realizations
// (diagnosis/scalars.hpp).
void register_diagnose(CLI::App& app);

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
int run_diagnose(const DiagnoseOptions& o);
}  // namespace trench::apps
