#pragma once
// Pictures of a built soil bin (`trench-simulation soil-bin`), through viz_offscreen/: a
// cross-section across the bin at mid-length and a side view, both coloured by layer.
#include <filesystem>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "dem/soil_bin.hpp"

namespace trench::apps {

// True when offscreen rendering can run (an X display, real or Xvfb); *why gets the reason.
bool soil_bin_display_available(std::string* why);

// For the command line, before the (long) build: when there is no X display and xvfb-run is
// installed, re-executes this very process under `xvfb-run -a` (once: the environment variable
// TRENCH_UNDER_XVFB marks the child) and does not return. Returns normally when a display is
// there, or when it cannot help (no xvfb-run, already the child, no /proc/self/cmdline): the
// command then builds the bin and reports why the PNGs were skipped.
void soil_bin_reexec_under_xvfb_if_needed();

struct SoilBinPictures {
  std::vector<std::string> files;   // written, relative to the folder
  std::string skipped;              // why nothing was drawn (empty when drawn)
};

// Writes DIR/cross_section.png (the slab |x - length/2| < 0.75 d_max, looking along -x: y to
// the right, z up) and DIR/side.png (looking along +y), coloured by the particles' layers; each
// picture is `width` pixels wide and as high as the framed bin's aspect asks (at most
// `max_height`, at least 360). Without
// an X display, or when rendering fails, writes nothing and says why in `skipped`.
SoilBinPictures draw_soil_bin_pictures(const std::filesystem::path& dir, const dem::SoilBinSpec& spec,
                                       const dem::Simulation& sim, const dem::SoilBinReport& rep, int width = 1600,
                                       int max_height = 900);

}  // namespace trench::apps
