#pragma once
// Pictures of a trench run (calls viz_offscreen/): PNG snapshots, ParaView series and VTK-chart
// plots, from plain data views of coupling::TrenchRun; the trench job (coupling/job/trench_job.hpp)
// draws through them.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "coupling/job/trench_job.hpp"
#include "coupling/trench_run.hpp"

namespace trench::apps {

// True when offscreen rendering can run (an X display, real or Xvfb); *why gets the reason.
bool pictures_display_available(std::string* why);

using jobs::PictureFrame;

class TrenchPictures : public jobs::TrenchJobPictures {
 public:
  // `series`: the ParaView series name (paraview/<series>_particles.pvd, <series>_tool.pvd).
  TrenchPictures(std::filesystem::path dir, const coupling::TrenchBin& bin, int width, int height,
                 std::string series = "trench");
  ~TrenchPictures() override;
  // Layer-coloured isometric view; with `all_views` also side, top, speed, bond damage and a
  // cross-section at section_x. Returns the files written (relative to dir).
  std::vector<std::string> snapshots(const PictureFrame& f, const std::string& tag, bool all_views,
                                     double section_x = 0, double section_half_width = 0.01) override;
  // One ParaView time step (particles .vtp with radius, velocity, layer, damage; tool .vtp; .pvd).
  void paraview_step(const PictureFrame& f) override;
  // Draft and vertical force (sensor and DEM sum) against tool travel, the data zone shaded.
  std::string force_plot(const coupling::TrenchRun& run, const coupling::TrenchResults& res) override;
  // One plot per station: profile before and after, z0, the trench edges and ridge heights.
  std::vector<std::string> profile_plots(const coupling::TrenchResults& res) override;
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
