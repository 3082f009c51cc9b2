#pragma once
// A synthetic particle bed for the viz tests: particles on a jittered grid in
// [0, lx] × [0, ly] × [−lz, 0], in three layers by depth (0 surface, 1 middle, 2 deep), and a
// box-shaped tool.
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "dem/types.hpp"

namespace viz_test {

struct Bed {
  std::vector<dem::Vec3> position, velocity;
  std::vector<double> radius, damage;
  std::vector<int> layer;
  double lx, ly, lz;
};

inline Bed make_bed(int nx, int ny, int nz, double spacing, unsigned seed = 1) {
  Bed b;
  b.lx = nx * spacing;
  b.ly = ny * spacing;
  b.lz = nz * spacing;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.05 * spacing, 0.05 * spacing);
  std::uniform_real_distribution<double> size(0.42 * spacing, 0.5 * spacing);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const dem::Vec3 p((i + 0.5) * spacing + jitter(rng), (j + 0.5) * spacing + jitter(rng),
                          -(k + 0.5) * spacing + jitter(rng));
        b.position.push_back(p);
        b.radius.push_back(size(rng));
        b.layer.push_back(std::min(2, 3 * k / nz));
        b.velocity.push_back(dem::Vec3(0.5 * p.x() / b.lx, 0.0, 0.1 * std::sin(20 * p.y())));
        b.damage.push_back(std::clamp(p.x() / b.lx, 0.0, 1.0));
      }
  return b;
}

struct BoxMesh {
  std::vector<dem::Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// An axis-aligned box [0, sx] × [0, sy] × [0, sz] in its own frame (12 outward triangles).
inline BoxMesh make_box(double sx, double sy, double sz) {
  BoxMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.emplace_back((c & 1) ? sx : 0.0, (c & 2) ? sy : 0.0, (c & 4) ? sz : 0.0);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

}  // namespace viz_test
