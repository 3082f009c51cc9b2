#pragma once
// The trench job (issue #4): from a loaded trench case to the run folder, shared by `run`,
// `synthesize` and `diagnose` (apps/). One function per stage (trench_job.cpp): the checks, the
// work folder DIR.partial, the tool mesh, the soil bin (built, loaded, or restored from the
// checkpoint), the case's [[effects]], the run loop (a SIGINT or SIGTERM writes a checkpoint for
// --resume), force.csv and profiles.csv, summary.json and the commit to DIR (runs/run_output.hpp).
//
// The pictures are the caller's (they need VTK; apps/trench_pictures.hpp draws them): the job
// hands plain views of the run (PictureFrame) to a TrenchJobPictures the caller makes.
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "case_io/trench_case.hpp"
#include "coupling/trench_run.hpp"

namespace trench::jobs {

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

// What the job asks of the pictures (apps/trench_pictures.hpp's TrenchPictures).
class TrenchJobPictures {
 public:
  virtual ~TrenchJobPictures() = default;
  // Layer-coloured isometric view; with `all_views` also side, top, speed, bond damage and a
  // cross-section at section_x. Returns the files written (relative to the folder).
  virtual std::vector<std::string> snapshots(const PictureFrame& f, const std::string& tag, bool all_views, double section_x = 0,
                                             double section_half_width = 0.01) = 0;
  // One ParaView time step.
  virtual void paraview_step(const PictureFrame& f) = 0;
  // Draft and vertical force against tool travel; one plot per station. Return the files written.
  virtual std::string force_plot(const coupling::TrenchRun& run, const coupling::TrenchResults& res) = 0;
  virtual std::vector<std::string> profile_plots(const coupling::TrenchResults& res) = 0;
};

// Makes the pictures of a run in `dir` (the work folder): the bin, the image size and the
// ParaView series name (paraview/<series>_particles.pvd, <series>_tool.pvd).
using PictureMaker = std::function<std::unique_ptr<TrenchJobPictures>(const std::filesystem::path& dir, const coupling::TrenchBin& bin,
                                                                      int width, int height, const std::string& series)>;

// The case's [[effects]] are applied once the bin is built or loaded, before the run, and listed in
// summary.json under "effects"; a run with effects cannot be resumed.
struct TrenchJob {
  cases::TrenchCase c;                 // loaded, overrides applied
  std::string source;                  // the case text, written as case.toml
  std::string out_dir = "out/trench";
  bool resume = false;
  bool pictures = true;                // and the case's [output] pictures: then `make_pictures` draws them
  PictureMaker make_pictures;
  std::function<void()> ensure_display;   // called first when pictures are drawn (may re-exec under xvfb-run)
  // the mesh of a case without [tool] mesh (the default shovel, an STL file's bytes)
  std::span<const unsigned char> default_mesh_stl;
  std::string default_mesh_label = "(embedded meshes/shovel_default.stl)";
  long long stop_after_steps = 0;      // tests: act as if interrupted (SIGINT) after this many run steps
  bool allow_large = false;            // build a bin beyond the available memory
  std::size_t parallel_min = 0;        // tests: > 0: fewest particles / near-tool particles for the threaded paths
  int raise_at_output = 0;             // tests: > 0: raise this signal once force.csv is written
  // Called when the run is complete and measured, before its folder is written and committed,
  // with the finished run, its results and the summary (as summary.json will hold it).
  std::function<void(const coupling::TrenchRun&, const coupling::TrenchResults&, const nlohmann::json&)> on_finish;
};

// Returns 0 on success, 130 when interrupted (checkpoint written); throws on errors. A SIGINT or
// SIGTERM while the outputs are being written does not stop them: they are completed and
// committed first (a --resume afterwards finds the run complete and returns 0).
int run_trench_job(const TrenchJob& job);

}  // namespace trench::jobs
