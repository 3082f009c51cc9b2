#include "apps/soil_bin_pictures.hpp"
#include "apps/xvfb_reexec.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "viz_offscreen/viz.hpp"
#include "common/text.hpp"

namespace fs = std::filesystem;

namespace trench::apps {

bool soil_bin_display_available(std::string* why) { return viz::display_available(why); }

namespace {

using trench::text::fmt;

}  // namespace

void soil_bin_reexec_under_xvfb_if_needed() {
  std::string why;
  const bool has = viz::display_available(&why);
  reexec_under_xvfb_or_skip_pictures("soil-bin", has, why);
}

SoilBinPictures draw_soil_bin_pictures(const fs::path& dir, const dem::SoilBinSpec& spec, const dem::Simulation& sim,
                                       const dem::SoilBinReport& rep, int width, int max_height) {
  SoilBinPictures out;
  std::string why;
  if (!viz::display_available(&why)) {
    out.skipped = "no X display (" + why +
                  "): cross_section.png and side.png were not drawn. Run the command under `xvfb-run -a` (package "
                  "xvfb; the command re-runs itself under it when xvfb-run is installed) or with DISPLAY set.";
    return out;
  }
  const auto& P = sim.particles;
  viz::ParticleView pv;
  pv.position = P.x;
  pv.radius = P.radius;
  pv.layer = P.layer;
  std::vector<std::string> names;
  for (const auto& L : spec.layers) names.push_back(L.name);
  std::string fractions;
  for (const auto& L : rep.layers) fractions += (fractions.empty() ? "" : " / ") + fmt("%.3f", L.solid_fraction);
  const double m = 0.5 * spec.max_diameter();
  // picture height from the framed box's aspect (plus room for the title), so the bin fills it
  auto height_for = [&](double w_box, double h_box) {
    const int h = static_cast<int>(width * h_box / w_box * 1.15) + 90;
    return std::clamp(h, 360, std::max(360, max_height));
  };
  try {
    {
      viz::SnapshotSpec s;
      s.particles = pv;
      s.colour_by = viz::ColourBy::Layer;
      s.layer_names = names;
      s.camera = viz::CameraPreset::CrossSection;
      s.section_x0 = 0.5 * spec.length;
      s.section_half_width = 0.75 * spec.max_diameter();
      s.frame = std::array<double, 6>{0, spec.length, -0.5 * spec.width - m, 0.5 * spec.width + m, -spec.depth - m, m};
      s.width = width;
      s.height = height_for(spec.width + 2 * m, spec.depth + 2 * m);
      s.title = "cross-section x = " + fmt("%.3f m", s.section_x0) + " (slab " + fmt("%.0f mm", 2e3 * s.section_half_width) +
                "); solid fraction " + fractions;
      s.path = dir / "cross_section.png";
      viz::render_snapshot(s);
      out.files.push_back("cross_section.png");
    }
    {
      viz::SnapshotSpec s;
      s.particles = pv;
      s.colour_by = viz::ColourBy::Layer;
      s.layer_names = names;
      s.camera = viz::CameraPreset::Side;
      s.frame = std::array<double, 6>{-m, spec.length + m, -0.5 * spec.width, 0.5 * spec.width, -spec.depth - m, m};
      s.width = width;
      s.height = height_for(spec.length + 2 * m, spec.depth + 2 * m);
      s.title = "side view, " + fmt("%.3g", spec.length) + " x " + fmt("%.3g", spec.width) + " x " +
                fmt("%.3g m", spec.depth) + ", " + std::to_string(rep.particles) + " particles of " +
                fmt("%.3g mm", 1e3 * spec.mean_diameter());
      s.path = dir / "side.png";
      viz::render_snapshot(s);
      out.files.push_back("side.png");
    }
  } catch (const std::exception& e) {
    out.skipped = std::string("rendering failed: ") + e.what();
  }
  return out;
}

}  // namespace trench::apps
