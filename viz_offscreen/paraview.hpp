#pragma once
// ParaView output: particles and tool meshes as XML PolyData (.vtp, binary appended, zlib), and
// .pvd collections listing the time steps. Every file is written under a temporary name and
// renamed into place; the .pvd is rewritten after every step, so a run cut short still leaves a
// complete collection of the steps written so far.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "viz_offscreen/views.hpp"

namespace viz {

/// Points (one vertex cell each) with point data: "radius"; "velocity" (3 components) if given;
/// "layer" (Int32) if given; p.scalar under p.scalar_name if given; each extra array by its name.
/// Throws std::invalid_argument on length mismatch or duplicate array names, std::runtime_error
/// if writing fails.
void write_particles_vtp(const std::filesystem::path& path, const ParticleView& p,
                         std::span<const NamedScalars> extra = {});

/// Triangles with each mesh's pose applied (world coordinates). With several meshes, a cell
/// array "mesh_id" tells them apart.
void write_mesh_vtp(const std::filesystem::path& path, std::span<const MeshView> meshes);
void write_mesh_vtp(const std::filesystem::path& path, const MeshView& mesh);

/// A .pvd collection file.
class PvdCollection {
 public:
  explicit PvdCollection(std::filesystem::path pvd_path);

  /// Adds a data set and rewrites the .pvd atomically. `file` is stored relative to the .pvd's
  /// folder (an absolute path is made relative to it).
  void add(double time, const std::filesystem::path& file, int part = 0);

  /// Rewrites the .pvd atomically (add() already does).
  void write() const;

  const std::filesystem::path& path() const { return path_; }
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    double time;
    int part;
    std::string file;
  };
  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

/// A particle series and a tool series in one folder:
///   <folder>/<name>_particles.pvd, <folder>/<name>_particles_000000.vtp, ...
///   <folder>/<name>_tool.pvd,      <folder>/<name>_tool_000000.vtp, ...  (steps with meshes)
class ParaViewSeries {
 public:
  explicit ParaViewSeries(std::filesystem::path folder, std::string name = "trench");

  /// Writes one time step (the .vtp files first, then the updated .pvd files).
  void write_step(double time, const ParticleView& particles,
                  std::span<const MeshView> meshes = {}, std::span<const NamedScalars> extra = {});

  std::size_t steps() const { return step_; }
  const PvdCollection& particles_pvd() const { return particles_; }
  const PvdCollection& tool_pvd() const { return tool_; }

 private:
  std::filesystem::path folder_;
  std::string name_;
  std::size_t step_ = 0;
  PvdCollection particles_;
  PvdCollection tool_;
};

}  // namespace viz
