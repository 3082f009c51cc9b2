#pragma once
// Offscreen snapshots of the particle bed and the tool, written as PNG.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "viz_offscreen/colour.hpp"
#include "viz_offscreen/views.hpp"

namespace viz {

/// Camera presets; all use a parallel (orthographic) projection, z is up on screen except Top.
enum class CameraPreset {
  Side,          ///< looking along +y: x to the right, z up
  Top,           ///< looking down −z: x to the right, y up
  CrossSection,  ///< only the slab |x − section_x0| < section_half_width, looking along −x:
                 ///< y to the right, z up (particles selected by centre; meshes clipped)
  Isometric,     ///< looking along (−1, +1, −1)/√3 from the front-right, above; z up
};

enum class ColourBy {
  Layer,   ///< ParticleView::layer, categorical colours and a legend (SnapshotSpec::layer_names)
  Scalar,  ///< ParticleView::scalar with a continuous colour map and a scalar bar
  Speed,   ///< |ParticleView::velocity| with a continuous colour map and a scalar bar
};

enum class GlyphMode {
  Auto,     ///< Spheres up to kAutoSphereLimit drawn particles, Splats above
  Spheres,  ///< true sphere meshes (icosphere instances, vtkGlyph3DMapper): correct occlusion
  Splats,   ///< shaded sphere impostors (vtkPointGaussianMapper): fastest, for large beds
};
inline constexpr std::size_t kAutoSphereLimit = 60'000;

struct SnapshotSpec {
  ParticleView particles;
  std::vector<MeshView> meshes;  ///< drawn grey and opaque

  ColourBy colour_by = ColourBy::Layer;
  ColourMap colour_map = ColourMap::Viridis;  ///< for Scalar / Speed (Layer is categorical)
  std::optional<std::pair<double, double>> scalar_range;  ///< default: data min … max
  std::vector<std::string> layer_names{"surface", "middle", "deep"};
  std::string scalar_title;  ///< scalar-bar title; default scalar_name or "speed [m/s]"

  CameraPreset camera = CameraPreset::Isometric;
  double section_x0 = 0.0;            ///< m, CrossSection only
  double section_half_width = 0.01;   ///< m, CrossSection only
  /// Box to frame {xmin, xmax, ymin, ymax, zmin, zmax}; default: everything drawn.
  std::optional<std::array<double, 6>> frame;

  int width = 1600;
  int height = 900;
  std::string title;
  Rgb background{255, 255, 255};
  GlyphMode glyphs = GlyphMode::Auto;
  int sphere_subdivisions = 1;  ///< icosphere level for Spheres: 0 → 20, 1 → 80, 2 → 320 triangles

  std::filesystem::path path;  ///< PNG written to a temporary name, then renamed into place
};

struct SnapshotResult {
  std::size_t particles_drawn = 0;
  GlyphMode glyphs_used = GlyphMode::Spheres;
  double seconds = 0.0;  ///< wall time of the whole call
};

/// Renders the snapshot offscreen and writes spec.path. Throws DisplayError without an X server,
/// std::invalid_argument for inconsistent input, std::runtime_error if writing fails.
SnapshotResult render_snapshot(const SnapshotSpec& spec);

}  // namespace viz
