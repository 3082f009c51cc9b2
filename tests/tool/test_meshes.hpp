#pragma once
// Small meshes built in code for the tool tests.
#include "tool/mesh.hpp"

#include <filesystem>
#include <random>
#include <string>

namespace tool_test {

using tool::TriangleMesh;
using tool::Vec3;

/// Axis-aligned box [lo, hi], 8 vertices, 12 outward triangles.
inline TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  // Quads with outward normals (vertex bit 0 = x, bit 1 = y, bit 2 = z).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

inline TriangleMesh unit_cube() { return box(Vec3(0, 0, 0), Vec3(1, 1, 1)); }

/// Unit square in z = 0 as two triangles sharing the diagonal (0,0,0)–(1,1,0) (vertices 0, 2).
inline TriangleMesh two_triangle_square() {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

/// A fresh scratch directory for files written by a test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() /
             ("trench_tool_" + name + "_" + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace tool_test
