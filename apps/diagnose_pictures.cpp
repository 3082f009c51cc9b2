#include "apps/diagnose_pictures.hpp"
#include "common/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "apps/xvfb_reexec.hpp"
#include "diagnosis/residuals.hpp"
#include "viz_offscreen/display.hpp"
#include "viz_offscreen/plot.hpp"

namespace fs = std::filesystem;

namespace trench::apps {
namespace {

const viz::Rgb kRecorded{120, 120, 120}, kBase{0, 114, 178}, kFitted{213, 94, 0}, kRegion{204, 121, 167}, kBand{90, 90, 90};

using trench::text::fmt;

viz::PlotSeries line(const std::string& name, std::vector<double> x, std::vector<double> y, viz::Rgb c, float w) {
  viz::PlotSeries s{name, std::move(x), std::move(y)};
  s.colour = c;
  s.width = w;
  return s;
}

std::vector<double> scaled(const std::vector<double>& v, double k) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = k * v[i];
  return out;
}

std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = a[i] - b[i];
  return out;
}

// The located regions as horizontal segments at their mean residual (scale: of x and of y).
viz::PlotSeries region_segments(const std::vector<diagnosis::Region>& regions, double kx, double ky, const std::string& name) {
  viz::PlotSeries s{name, {}, {}};
  for (const auto& r : regions) {
    s.x.insert(s.x.end(), {kx * r.from, kx * r.to});
    s.y.insert(s.y.end(), {ky * r.mean_residual, ky * r.mean_residual});
  }
  s.style = viz::PlotSeries::Style::Segments;
  s.colour = kRegion;
  s.width = 5.0f;
  return s;
}

// Finite points of (x, y) only (profiles hold NaN outside the simulated range).
viz::PlotSeries finite_line(const std::string& name, const std::vector<double>& x, const std::vector<double>& y, viz::Rgb c, float w) {
  viz::PlotSeries s{name, {}, {}};
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
  s.colour = c;
  s.width = w;
  return s;
}

}  // namespace

std::vector<double> running_mean(const std::vector<double>& y, int window) {
  const int n = static_cast<int>(y.size());
  const int w = std::max(1, window);
  std::vector<double> out(y.size());
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - w / 2), b = std::min(n - 1, i + (w - 1) / 2);
    double s = 0;
    for (int k = a; k <= b; ++k) s += y[static_cast<std::size_t>(k)];
    out[static_cast<std::size_t>(i)] = s / (b - a + 1);
  }
  return out;
}

int correlation_window(double rho) {
  if (!(rho > 0)) return 1;
  const double r = std::min(rho, 0.98);
  return std::max(1, static_cast<int>(std::lround((1 + r) / (1 - r))));
}

void diagnose_reexec_under_xvfb_if_needed() {
  std::string why;
  const bool has = viz::display_available(&why);
  reexec_under_xvfb_or_skip_pictures("diagnose", has, why);
}

DiagnosisPictures draw_diagnosis_pictures(const fs::path& dir, const diagnosis::Recording& rec, const diagnosis::Diagnosis& d) {
  DiagnosisPictures out;
  std::string why;
  if (!viz::display_available(&why)) {
    out.skipped = pictures_not_drawn_no_display(why, "draft.png, draft_residual.png, profile.png, profile_residual.png");
    return out;
  }
  try {
    const bool fitted = !d.accepted.empty();
    const std::string fit_name = fitted ? "fitted model" : "fitted model (= base: nothing accepted)";
    // ---- draft along travel
    const diagnosis::AlignedForce a = diagnosis::align_force(rec, d.base.force);
    const diagnosis::AlignedForce b = diagnosis::align_force(rec, d.final_model.force);
    if (a.size() >= 2) {
      const int w = correlation_window(d.rho_force);
      const double dx = (a.x.back() - a.x.front()) / static_cast<double>(a.size() - 1);
      const std::string avg = "running means over " + fmt("%.0f", 1e3 * w * dx) + " mm (" + std::to_string(w) +
                              " samples: the noise's correlation length)";
      viz::PlotSpec p;
      p.title = "Draft along travel, " + avg;
      p.xlabel = "tool travel x (m)";
      p.ylabel = "draft force (N)";
      p.series.push_back(line("recording (raw samples)", a.x, a.fx_rec, {200, 200, 200}, 1.0f));
      p.series.push_back(line("recording", a.x, running_mean(a.fx_rec, w), kRecorded, 3.0f));
      p.series.push_back(line("base model", a.x, running_mean(a.fx_sim, w), kBase, 3.0f));
      p.series.push_back(line(fit_name, b.x, running_mean(b.fx_sim, w), kFitted, 3.0f));
      p.shaded_x = std::make_pair(rec.conditions.zone_x0, rec.conditions.zone_x1);
      for (const auto& r : d.located_base.force.regions) {
        p.markers.push_back({viz::Marker::Orientation::Vertical, r.from, "region from " + fmt("%.3f", r.from) + " m", kRegion});
        p.markers.push_back({viz::Marker::Orientation::Vertical, r.to, "to " + fmt("%.3f", r.to) + " m", kRegion});
      }
      p.path = dir / "draft.png";
      viz::render_plot(p);
      out.files.push_back("draft.png");

      viz::PlotSpec q;
      q.title = "Draft residual (recording - model), " + avg;
      q.xlabel = "tool travel x (m)";
      q.ylabel = "draft residual (N)";
      q.series.push_back(line("recording - base", a.x, running_mean(minus(a.fx_rec, a.fx_sim), w), kBase, 2.5f));
      q.series.push_back(line("recording - " + fit_name, b.x, running_mean(minus(b.fx_rec, b.fx_sim), w), kFitted, 2.5f));
      if (!d.located_base.force.regions.empty())
        q.series.push_back(region_segments(d.located_base.force.regions, 1.0, 1.0, "located region: its mean residual against the base"));
      diagnosis::NoiseEstimate ne;
      ne.sigma = d.sigma_force;
      ne.rho = std::clamp(d.rho_force, 0.0, 0.98);
      if (ne.sigma > 0) {
        const double s2 = 2 * std::sqrt(diagnosis::variance_of_mean(ne, static_cast<std::size_t>(w)));
        q.markers.push_back({viz::Marker::Orientation::Horizontal, s2, "+2 sd of a running mean under the noise", kBand});
        q.markers.push_back({viz::Marker::Orientation::Horizontal, -s2, "-2 sd", kBand});
      }
      q.markers.push_back({viz::Marker::Orientation::Horizontal, 0.0, "", kRecorded});
      q.path = dir / "draft_residual.png";
      viz::render_plot(q);
      out.files.push_back("draft_residual.png");
    }
    // ---- profiles across the track (station averages)
    const auto pa = diagnosis::align_profiles(rec, d.base.profiles);
    const auto pb = diagnosis::align_profiles(rec, d.final_model.profiles);
    const diagnosis::MeanProfileResidual ma = diagnosis::mean_profile_residual(pa);
    const diagnosis::MeanProfileResidual mb = diagnosis::mean_profile_residual(pb);
    if (ma.y.size() >= 2) {
      const std::string n = std::to_string(pa.size());
      viz::PlotSpec p;
      p.title = "Surface across the track, mean of " + n + " station(s)";
      p.xlabel = "lateral position y (mm)";
      p.ylabel = "surface height z (mm, 0 = original surface)";
      p.series.push_back(finite_line("recording", scaled(ma.y, 1e3), scaled(ma.z_rec, 1e3), kRecorded, 3.0f));
      p.series.push_back(finite_line("base model", scaled(ma.y, 1e3), scaled(ma.z_sim, 1e3), kBase, 3.0f));
      p.series.push_back(finite_line(fit_name, scaled(mb.y, 1e3), scaled(mb.z_sim, 1e3), kFitted, 3.0f));
      p.path = dir / "profile.png";
      viz::render_plot(p);
      out.files.push_back("profile.png");

      viz::PlotSpec q;
      q.title = "Surface residual (recording - model), mean of " + n + " station(s)";
      q.xlabel = "lateral position y (mm)";
      q.ylabel = "surface residual (mm)";
      q.series.push_back(finite_line("recording - base", scaled(ma.y, 1e3), scaled(ma.residual, 1e3), kBase, 2.5f));
      q.series.push_back(finite_line("recording - " + fit_name, scaled(mb.y, 1e3), scaled(mb.residual, 1e3), kFitted, 2.5f));
      if (!d.located_base.profile.regions.empty())
        q.series.push_back(region_segments(d.located_base.profile.regions, 1e3, 1e3, "located band: its mean residual against the base"));
      if (d.sigma_profile > 0) {
        q.markers.push_back({viz::Marker::Orientation::Horizontal, 2e3 * d.sigma_profile, "+2 sd of the profile noise", kBand});
        q.markers.push_back({viz::Marker::Orientation::Horizontal, -2e3 * d.sigma_profile, "-2 sd", kBand});
      }
      q.markers.push_back({viz::Marker::Orientation::Horizontal, 0.0, "", kRecorded});
      q.path = dir / "profile_residual.png";
      viz::render_plot(q);
      out.files.push_back("profile_residual.png");
    }
  } catch (const std::exception& e) {
    out.files.clear();
    out.skipped = std::string("rendering failed: ") + e.what();
  }
  return out;
}

std::string diagnosis_pictures_md(const DiagnosisPictures& p) {
  std::string m = "\n## Pictures\n\n";
  if (!p.skipped.empty()) return m + "None: " + p.skipped + "\n";
  if (p.files.empty()) return m + "None: the recording has no force samples or profile points in the data zone to draw.\n";
  for (const auto& f : p.files) m += "![" + f + "](" + f + ")\n";
  return m;
}

}  // namespace trench::apps
