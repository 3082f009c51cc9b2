#pragma once
// Plain, non-owning views of the data viz_offscreen draws or writes. The rest of the program
// fills these from its own stores (no dem/ internals are seen here beyond dem/types.hpp).
#include <array>
#include <span>
#include <string>

#include "dem/types.hpp"

namespace viz {

/// Particles: every non-empty span has one entry per particle (position.size()).
struct ParticleView {
  std::span<const dem::Vec3> position;  ///< m, trench frame (x travel, y across, z up)
  std::span<const double> radius;       ///< m
  std::span<const double> scalar;       ///< optional: the colouring / extra scalar
  std::string scalar_name;              ///< name of `scalar` (array name, scalar-bar title)
  std::span<const dem::Vec3> velocity;  ///< optional, m/s
  std::span<const int> layer;           ///< optional: 0 surface, 1 middle, 2 deep, ...
};

/// A triangle mesh in its own frame, placed in the world by `pose` (world = pose * local).
struct MeshView {
  std::span<const dem::Vec3> vertices;
  std::span<const std::array<int, 3>> triangles;
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
};

/// An extra named per-particle scalar array (ParaView output).
struct NamedScalars {
  std::string name;
  std::span<const double> values;
};

/// Checks the view's spans agree in length; throws std::invalid_argument naming the culprit.
void validate(const ParticleView& p);
/// Checks triangle indices are in range; throws std::invalid_argument.
void validate(const MeshView& m);

}  // namespace viz
