#include "apps/trench_pictures.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "viz_offscreen/viz.hpp"
#include "common/text.hpp"

namespace fs = std::filesystem;

namespace trench::apps {

bool pictures_display_available(std::string* why) { return viz::display_available(why); }

struct TrenchPictures::Impl {
  std::unique_ptr<viz::ParaViewSeries> series;
};

TrenchPictures::TrenchPictures(fs::path dir, const coupling::TrenchBin& bin, int width, int height, std::string series)
    : dir_(std::move(dir)), bin_(bin), w_(width), h_(height), series_(std::move(series)), impl_(new Impl) {
  fs::create_directories(dir_);
}

TrenchPictures::~TrenchPictures() { delete impl_; }

std::size_t TrenchPictures::paraview_steps() const { return impl_->series ? impl_->series->steps() : 0; }

namespace {

viz::ParticleView view_of(const PictureFrame& f) {
  viz::ParticleView p;
  p.position = f.x;
  p.radius = f.r;
  p.velocity = f.v;
  p.layer = f.layer;
  return p;
}

std::vector<viz::MeshView> meshes_of(const PictureFrame& f) {
  std::vector<viz::MeshView> m;
  if (f.mesh) {
    viz::MeshView v;
    v.vertices = f.mesh->vertices;
    v.triangles = f.mesh->triangles;
    v.pose = Eigen::Affine3d(f.pose.matrix());
    m.push_back(v);
  }
  return m;
}

using trench::text::fmt;

}  // namespace

std::vector<std::string> TrenchPictures::snapshots(const PictureFrame& f, const std::string& tag, bool all_views,
                                                   double section_x, double section_half_width) {
  std::vector<std::string> out;
  const std::array<double, 6> frame{-0.2, bin_.length, -0.5 * bin_.width, 0.5 * bin_.width, -bin_.depth, 0.25};
  auto base = [&](viz::CameraPreset cam, viz::ColourBy by, const std::string& name, const std::string& title) {
    viz::SnapshotSpec s;
    s.particles = view_of(f);
    s.meshes = meshes_of(f);
    s.colour_by = by;
    s.camera = cam;
    s.frame = frame;
    s.width = w_;
    s.height = h_;
    s.title = title + fmt(", t = %.3f s", f.time);
    s.path = dir_ / name;
    return s;
  };
  auto render = [&](viz::SnapshotSpec s) {
    viz::render_snapshot(s);
    out.push_back(s.path.filename().string());
  };
  render(base(viz::CameraPreset::Isometric, viz::ColourBy::Layer, "snapshot_" + tag + "_layers.png", "soil layers"));
  if (!all_views) return out;
  render(base(viz::CameraPreset::Side, viz::ColourBy::Layer, "snapshot_" + tag + "_side.png", "side view, soil layers"));
  render(base(viz::CameraPreset::Top, viz::ColourBy::Layer, "snapshot_" + tag + "_top.png", "top view, soil layers"));
  {
    auto s = base(viz::CameraPreset::Isometric, viz::ColourBy::Speed, "snapshot_" + tag + "_speed.png", "particle speed");
    s.colour_map = viz::ColourMap::Viridis;
    s.scalar_title = "speed [m/s]";
    render(s);
  }
  if (!f.damage.empty()) {
    auto s = base(viz::CameraPreset::Isometric, viz::ColourBy::Scalar, "snapshot_" + tag + "_damage.png", "bond damage");
    s.particles.scalar = f.damage;
    s.particles.scalar_name = "bond damage";
    s.colour_map = viz::ColourMap::Inferno;
    s.scalar_range = std::make_pair(0.0, 1.0);
    s.scalar_title = "broken bond fraction";
    render(s);
  }
  {
    auto s = base(viz::CameraPreset::CrossSection, viz::ColourBy::Layer, "snapshot_" + tag + "_section.png",
                  "cross-section at x = " + fmt("%.3f m", section_x));
    s.section_x0 = section_x;
    s.section_half_width = section_half_width;
    render(s);
  }
  return out;
}

void TrenchPictures::paraview_step(const PictureFrame& f) {
  if (!impl_->series) impl_->series = std::make_unique<viz::ParaViewSeries>(dir_ / "paraview", series_);
  const auto meshes = meshes_of(f);
  std::vector<viz::NamedScalars> extra;
  if (!f.damage.empty()) extra.push_back({"bond_damage", f.damage});
  impl_->series->write_step(f.time, view_of(f), meshes, extra);
}

std::string TrenchPictures::force_plot(const coupling::TrenchRun& run, const coupling::TrenchResults& res) {
  const double g = 9.81 * res.tool_mass;
  viz::PlotSeries d_s{"draft, load sensor", {}, {}}, d_d{"draft, DEM contact sum", {}, {}};
  viz::PlotSeries v_s{"vertical, load sensor (weight removed)", {}, {}}, v_d{"vertical, DEM contact sum", {}, {}};
  for (const auto& s : run.trace()) {
    d_s.x.push_back(s.tool_x);
    d_s.y.push_back(s.sensor.x());
    d_d.x.push_back(s.tool_x);
    d_d.y.push_back(-s.soil.x());
    v_s.x.push_back(s.tool_x);
    v_s.y.push_back(-s.sensor.z() + g);
    v_d.x.push_back(s.tool_x);
    v_d.y.push_back(s.soil.z());
  }
  viz::PlotSpec p;
  p.title = "Tool force against travel (draft mean " + fmt("%.1f N", res.draft) + " over the data zone)";
  p.xlabel = "tool tip x [m]";
  p.ylabel = "force [N]";
  p.series = {d_s, d_d, v_s, v_d};
  p.shaded_x = std::make_pair(res.zone_x0, res.zone_x1);
  viz::Marker m;
  m.orientation = viz::Marker::Orientation::Horizontal;
  m.value = res.draft;
  m.label = "mean draft " + fmt("%.1f N", res.draft);
  p.markers.push_back(m);
  p.width = w_;
  p.height = h_ * 7 / 9;
  p.path = dir_ / "force.png";
  viz::render_plot(p);
  return "force.png";
}

namespace {
viz::PlotSpec profile_spec(const coupling::StationResult& s, int w, int h) {
  viz::PlotSpec p;
  viz::PlotSeries before{"surface before", {}, {}}, after{"surface after", {}, {}};
  for (std::size_t i = 0; i < s.before.y.size(); ++i)
    if (!std::isnan(s.before.z[i])) {
      before.x.push_back(s.before.y[i]);
      before.y.push_back(s.before.z[i] * 1e3);
    }
  for (std::size_t i = 0; i < s.after.y.size(); ++i)
    if (!std::isnan(s.after.z[i])) {
      after.x.push_back(s.after.y[i]);
      after.y.push_back(s.after.z[i] * 1e3);
    }
  p.series = {before, after};
  const auto& m = s.measure;
  p.title = "Surface profile at x = " + fmt("%.3f m", s.after.station_x) +
            (m.valid ? ": width " + fmt("%.0f mm", m.width * 1e3) + ", ridge height " + fmt("%.1f mm", m.ridge_height * 1e3)
                     : std::string(": no trench found"));
  p.xlabel = "y across the track [m]";
  p.ylabel = "surface height z [mm]";
  auto mark = [&](viz::Marker::Orientation o, double v, const std::string& label) {
    viz::Marker k;
    k.orientation = o;
    k.value = v;
    k.label = label;
    p.markers.push_back(k);
  };
  using O = viz::Marker::Orientation;
  mark(O::Horizontal, s.z0 * 1e3, "original surface z0");
  if (m.valid) {
    mark(O::Vertical, m.left_edge, "trench edge");
    mark(O::Vertical, m.right_edge, "trench edge");
    if (!std::isnan(m.ridge_left)) mark(O::Horizontal, (s.z0 + m.ridge_left) * 1e3, "left ridge " + fmt("%.1f mm", m.ridge_left * 1e3));
    if (!std::isnan(m.ridge_right))
      mark(O::Horizontal, (s.z0 + m.ridge_right) * 1e3, "right ridge " + fmt("%.1f mm", m.ridge_right * 1e3));
  }
  p.width = w;
  p.height = h;
  return p;
}
}  // namespace

std::vector<std::string> TrenchPictures::profile_plots(const coupling::TrenchResults& res) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < res.stations.size(); ++k) {
    viz::PlotSpec p = profile_spec(res.stations[k], w_, h_ * 7 / 9);
    const std::string name = "profile_station_" + std::to_string(k + 1) + ".png";
    p.path = dir_ / name;
    viz::render_plot(p);
    out.push_back(name);
  }
  return out;
}

}  // namespace trench::apps
