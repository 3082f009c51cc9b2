#pragma once
// Shared check for the tests of the checked-in shovel meshes: the file at `path` (relative to
// the source tree) must be what the generator writes today (float32 coordinates in the file).
#include "tool/mesh.hpp"

#include <catch2/catch.hpp>

#include <string>

inline void check_stl_is_current(const std::string& relative_path, const tool::TriangleMesh& fresh) {
  const std::string path = std::string(TRENCH_SOURCE_DIR) + "/" + relative_path;
  INFO(path);
  const auto loaded = tool::load_mesh(path);
  CHECK(loaded.report.triangles == fresh.size());
  CHECK(loaded.report.vertices == fresh.vertices.size());
  CHECK(loaded.report.topology.boundary_edges == 0);
  CHECK(loaded.report.topology.misoriented_edges == 0);
  CHECK(loaded.report.warnings.empty());
  REQUIRE(loaded.report.solid);
  const auto mp = tool::mass_properties(fresh, 7850.0);
  CHECK(loaded.report.solid->volume == Approx(mp.volume).epsilon(1e-5));
  CHECK((loaded.report.solid->centroid - mp.centroid).norm() < 1e-6);
  CHECK((loaded.report.solid->inertia - mp.inertia).norm() < 1e-4 * mp.inertia.norm());
}
