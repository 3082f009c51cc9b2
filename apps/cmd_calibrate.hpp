#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {
// `trench-simulation calibrate --plan FILE.toml --out DIR [--workers N]` (calibration/pipeline/calibrate.hpp):
// runs the plan's DEM lab tests as child processes (`trench-simulation lab <test>`, one thread
// each, up to `workers` at once), each cached in DIR/runs/<hash>/ (its case.toml, log.txt and
// out/), so a rerun or an interrupted calibration only runs what is missing.
void register_calibrate(CLI::App& app);
int run_calibrate(const std::string& plan_path, const std::string& out_dir, int workers, bool pictures = true);
}  // namespace trench::apps
