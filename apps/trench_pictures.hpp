#pragma once
// Pictures of a trench run (the only app file that calls viz_offscreen/): PNG snapshots, ParaView
// series and VTK-chart plots, from plain data views of coupling::TrenchRun.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "coupling/trench_run.hpp"

namespace trench::apps {

// True when offscreen rendering can run (an X display, real or Xvfb); *why gets the reason.
bool pictures_display_available(std::string* why);

// One instant of the run, as plain views.
struct PictureFrame {
  std::span<const dem::Vec3> x, v;
  std::span<const double> r;
  std::span<const int> layer;
  std::span<const double> damage;   // bond damage per particle, 0..1 (may be empty)
  const tool::TriangleMesh* mesh = nullptr;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double time = 0;                  // s since the tool started
};

class TrenchPictures {
 public:
  // `series`: the ParaView series name (paraview/<series>_particles.pvd, <series>_tool.pvd).
  TrenchPictures(std::filesystem::path dir, const coupling::TrenchBin& bin, int width, int height,
                 std::string series = "trench");
  ~TrenchPictures();
  // Layer-coloured isometric view; with `all_views` also side, top, speed, bond damage and a
  // cross-section at section_x. Returns the files written (relative to dir).
  std::vector<std::string> snapshots(const PictureFrame& f, const std::string& tag, bool all_views,
                                     double section_x = 0, double section_half_width = 0.01);
  // One ParaView time step (particles .vtp with radius, velocity, layer, damage; tool .vtp; .pvd).
  void paraview_step(const PictureFrame& f);
  // Draft and vertical force (sensor and DEM sum) against tool travel, the data zone shaded.
  std::string force_plot(const coupling::TrenchRun& run, const coupling::TrenchResults& res);
  // One plot per station: profile before and after, z0, the trench edges and ridge heights.
  std::vector<std::string> profile_plots(const coupling::TrenchResults& res);
  std::size_t paraview_steps() const;

 private:
  struct Impl;
  std::filesystem::path dir_;
  coupling::TrenchBin bin_;
  int w_, h_;
  std::string series_;
  Impl* impl_;
};

}  // namespace trench::apps
