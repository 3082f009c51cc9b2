#pragma once
// Pictures of a diagnosis (`trench-simulation diagnose`, issue #7 step 4), through
// viz_offscreen/'s render_plot:
//   draft.png            the recorded draft along travel (raw, thin) with the recording, the base
//                        model and the fitted model as running means over one correlation length
//                        of the noise; the data zone shaded, the located regions' ends marked;
//   draft_residual.png   recording - base and recording - fitted (running means), the located
//                        regions as their mean residual over their range, and +-2 sd of such a
//                        running mean under the noise;
//   profile.png          the station-averaged surface across the track: recording, base, fitted;
//   profile_residual.png recording - base and recording - fitted across the track, with the
//                        located bands and +-2 sd of the profile noise.
// Without an X display nothing is drawn and `skipped` says why (the command re-runs itself under
// `xvfb-run -a` when that is installed, as the other commands do).
#include <filesystem>
#include <string>
#include <vector>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/recording.hpp"

namespace trench::apps {

struct DiagnosisPictures {
  std::vector<std::string> files;   // written, relative to the folder
  std::string skipped;              // why nothing was drawn (empty when drawn)
};

// The running mean of y over `window` consecutive samples (centred; shorter at the ends). Empty
// in, empty out; window < 1 is taken as 1.
std::vector<double> running_mean(const std::vector<double>& y, int window);

// The window of the pictures' running means: the noise's integrated correlation time
// (1 + rho) / (1 - rho) samples, rounded, at least 1.
int correlation_window(double rho);

DiagnosisPictures draw_diagnosis_pictures(const std::filesystem::path& dir, const diagnosis::Recording& rec,
                                          const diagnosis::Diagnosis& d);

// The REPORT.md section that lists the pictures (or says why there are none).
std::string diagnosis_pictures_md(const DiagnosisPictures& p);

// When there is no X display and xvfb-run is in PATH: re-executes this process under
// `xvfb-run -a` (once) and does not return; else returns.
void diagnose_reexec_under_xvfb_if_needed();

}  // namespace trench::apps
