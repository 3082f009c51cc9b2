#pragma once
// Pictures of the lab tests (`trench-simulation lab aor|shear`), through viz_offscreen/'s
// render_plot: the pile's surface in every measuring plane with the fitted flank lines
// (pile.png), shear stress against displacement for every normal stress (shear.png).
// Without an X display nothing is drawn and `skipped` says why (the command re-runs itself under
// `xvfb-run -a` when that is installed, as the soil-bin command does).
#include <filesystem>
#include <string>
#include <vector>

#include "lab/aor.hpp"
#include "lab/shear.hpp"

namespace trench::apps {

struct LabPictures {
  std::vector<std::string> files;   // written, relative to the folder
  std::string skipped;              // why nothing was drawn (empty when drawn)
};

// When there is no X display and xvfb-run is in PATH: re-executes this process under
// `xvfb-run -a` (once, marked by TRENCH_UNDER_XVFB) and does not return; else returns.
void lab_reexec_under_xvfb_if_needed();

LabPictures draw_aor_pictures(const std::filesystem::path& dir, const lab::AorReport& rep, const std::string& title);
LabPictures draw_shear_pictures(const std::filesystem::path& dir, const lab::ShearReport& rep, const std::string& title);

}  // namespace trench::apps
