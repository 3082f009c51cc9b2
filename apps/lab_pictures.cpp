#include "apps/lab_pictures.hpp"
#include "apps/xvfb_reexec.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "viz_offscreen/display.hpp"
#include "viz_offscreen/plot.hpp"

namespace fs = std::filesystem;

namespace trench::apps {

namespace {
template <class F>
LabPictures draw(const std::string& names, F&& f) {
  LabPictures out;
  std::string why;
  if (!viz::display_available(&why)) {
    out.skipped = pictures_not_drawn_no_display(why, names);
    return out;
  }
  try {
    f(out);
  } catch (const std::exception& e) {
    out.files.clear();
    out.skipped = std::string("rendering failed: ") + e.what();
  }
  return out;
}
}  // namespace

void lab_reexec_under_xvfb_if_needed() {
  std::string why;
  const bool has = viz::display_available(&why);
  reexec_under_xvfb_or_skip_pictures("lab", has, why);
}

LabPictures draw_aor_pictures(const fs::path& dir, const lab::AorReport& rep, const std::string& title) {
  return draw("pile.png", [&](LabPictures& out) {
    viz::PlotSpec p;
    char t[300];
    std::snprintf(t, sizeof t, "%s: angle of repose %.2f +- %.2f deg (%d flanks)", title.c_str(), rep.pile.angle_deg,
                  rep.pile.angle_std_deg, rep.pile.valid_flanks);
    p.title = t;
    p.xlabel = "distance from the axis in the measuring plane (mm)";
    p.ylabel = "height above the plate (mm)";
    const auto& F = rep.pile.flanks;
    for (std::size_t k = 0; k + 1 < F.size(); k += 2) {   // one surface line per plane: -side then +side
      viz::PlotSeries s;
      char n[64];
      std::snprintf(n, sizeof n, "plane %.1f deg", F[k].azimuth_deg);
      s.name = n;
      const lab::FlankResult& neg = F[k].side < 0 ? F[k] : F[k + 1];
      const lab::FlankResult& pos = F[k].side < 0 ? F[k + 1] : F[k];
      for (std::size_t q = neg.s.size(); q-- > 0;) {
        s.x.push_back(-1e3 * neg.s[q]);
        s.y.push_back(1e3 * neg.z[q]);
      }
      for (std::size_t q = 0; q < pos.s.size(); ++q) {
        s.x.push_back(1e3 * pos.s[q]);
        s.y.push_back(1e3 * pos.z[q]);
      }
      if (s.x.size() >= 2) p.series.push_back(std::move(s));
    }
    for (const auto& f : F) {
      if (!f.valid) continue;
      viz::PlotSeries s;
      char n[64];
      std::snprintf(n, sizeof n, "fit %.1f deg %s: %.1f deg", f.azimuth_deg, f.side > 0 ? "+" : "-", f.angle_deg);
      s.name = n;
      for (double u : {0.1 * f.extent, f.extent}) {
        s.x.push_back(1e3 * f.side * u);
        s.y.push_back(1e3 * (f.line.intercept + f.line.slope * u));
      }
      p.series.push_back(std::move(s));
    }
    p.width = 1400;
    p.height = 800;
    p.path = dir / "pile.png";
    viz::render_plot(p);
    out.files.push_back("pile.png");
  });
}

LabPictures draw_shear_pictures(const fs::path& dir, const lab::ShearReport& rep, const std::string& title) {
  return draw("shear.png", [&](LabPictures& out) {
    viz::PlotSpec p;
    std::string t = title + ": shear stress against displacement";
    if (rep.has_mohr_coulomb) {
      char b[160];
      std::snprintf(b, sizeof b, " (c = %.1f kPa, phi = %.1f deg)", rep.mc.cohesion / 1e3, rep.mc.friction_angle_deg);
      t += b;
    }
    p.title = t;
    p.xlabel = "shear displacement (mm)";
    p.ylabel = "shear stress (kPa)";
    for (const auto& r : rep.runs) {
      viz::PlotSeries s;
      char n[96];
      std::snprintf(n, sizeof n, "%.0f kPa: peak %.1f kPa", r.target / 1e3, r.peak_tau / 1e3);
      s.name = n;
      for (const auto& q : r.samples) {
        s.x.push_back(1e3 * q.displacement);
        s.y.push_back(q.tau / 1e3);
      }
      if (s.x.size() >= 2) p.series.push_back(std::move(s));
    }
    p.width = 1200;
    p.height = 700;
    p.path = dir / "shear.png";
    viz::render_plot(p);
    out.files.push_back("shear.png");
  });
}

}  // namespace trench::apps
