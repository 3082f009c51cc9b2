#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {
// `trench-simulation soil-bin --case FILE.toml --out DIR [--threads N]`: builds the stratified
// soil bin of the case's [soil_bin] table, writes DIR/soil_bin.bin (state file, kind
// "soil-bin"), DIR/summary.json, DIR/case.toml and (with an X display, or re-run under
// xvfb-run -a; not with --no-pictures) DIR/cross_section.png and DIR/side.png coloured by layer.
void register_soil_bin(CLI::App& app);
// Returns 0 on success; throws CaseError / SoilBinError / std::exception on failure.
// Draws the PNGs only when a display is there (never re-executes; the CLI callback does that).
int run_soil_bin(const std::string& case_path, const std::string& out_dir, int threads_override, bool pictures = true,
                 bool allow_large = false);
}  // namespace trench::apps
