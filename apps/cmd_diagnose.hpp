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
// OUT/fit.csv (recording, base and fitted model along travel and across the stations) and each
// simulation's run folder under OUT/runs/. Unless --no-replicate, a second bin of seed
// base + kReplicateSeedOffset (OUT/soil_bin_replicate.bin; synthesize uses base + 1000 + S, so
// the two never share a seed) carries one more run of the base model: the difference of the two
// realizations is the null against which mismatches are judged (DiagnosisOptions::replicate).
void register_diagnose(CLI::App& app);

struct DiagnoseOptions {
  std::string case_path, recording_dir, out_dir;
  std::vector<std::string> effects;   // candidates to consider (empty: every registered effect)
  int threads = 0;
  int max_rounds = 4;
  bool replicate = true;
};
constexpr unsigned kReplicateSeedOffset = 500;
int run_diagnose(const DiagnoseOptions& o);
}  // namespace trench::apps
