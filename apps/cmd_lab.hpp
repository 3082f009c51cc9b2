#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {
// `trench-simulation lab aor --case FILE.toml --out DIR`: angle of repose (lab/aor.hpp); writes
// DIR/summary.json, DIR/surface.csv (surface points per plane and flank, with the fit window),
// DIR/flanks.csv (one fitted line per flank), DIR/case.toml and, with a display, DIR/pile.png.
// `trench-simulation lab shear --case FILE.toml --out DIR`: direct shear (lab/shear.hpp); writes
// DIR/summary.json, DIR/shear_<kPa>kPa.csv per normal stress, DIR/case.toml, DIR/shear.png.
void register_lab(CLI::App& app);
// Return 0 on success; throw CaseError / LabError / std::exception on failure.
int run_lab_aor(const std::string& case_path, const std::string& out_dir, int threads, bool pictures);
int run_lab_shear(const std::string& case_path, const std::string& out_dir, int threads, bool pictures);
}  // namespace trench::apps
