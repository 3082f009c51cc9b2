// Mesh loading, validation and mass properties.
#include "test_meshes.hpp"
#include "tool/mesh.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <numbers>

using namespace tool_test;
using Catch::Matchers::Contains;
using tool::load_mesh;
using tool::MeshError;
using tool::MeshLoadOptions;
using tool::Mat3;

namespace {

// Expects load_mesh(path) to throw MeshError whose message names the file and contains `what`.
void expect_load_error(const std::string& path, const std::string& what) {
  try {
    load_mesh(path);
    FAIL("load_mesh(" << path << ") did not throw");
  } catch (const MeshError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Contains(path));
    CHECK_THAT(e.what(), Contains(what));
  }
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

TEST_CASE("tool_mesh_load_errors", "[tool][mesh]") {
  const auto dir = scratch_dir("errors");
  SECTION("missing file") { expect_load_error((dir / "nope.stl").string(), "no such file"); }
  SECTION("empty file") {
    write_text(dir / "empty.stl", "");
    expect_load_error((dir / "empty.stl").string(), "empty");
  }
  SECTION("OBJ with vertices only") {
    write_text(dir / "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    expect_load_error((dir / "points.obj").string(), "no triangles");
  }
  SECTION("ASCII STL with no facets") {
    write_text(dir / "nofacets.stl", "solid empty\nendsolid empty\n");
    expect_load_error((dir / "nofacets.stl").string(), "no triangles");
  }
  SECTION("unparseable file") {
    write_text(dir / "garbage.stl", "this is not a mesh\n");
    expect_load_error((dir / "garbage.stl").string(), "nor an ASCII STL");
  }
  SECTION("NaN and infinity in an ASCII STL") {
    for (const char* bad : {"nan", "inf"}) {
      tool::write_stl_ascii((dir / "cube.stl").string(), unit_cube());
      std::ifstream in(dir / "cube.stl");
      std::string text((std::istreambuf_iterator<char>(in)), {});
      // Corrupt the first vertex line's last coordinate.
      const auto pos = text.find("vertex ");
      const auto eol = text.find('\n', pos);
      const auto last_space = text.rfind(' ', eol);
      text.replace(last_space + 1, eol - last_space - 1, bad);
      write_text(dir / "bad.stl", text);
      expect_load_error((dir / "bad.stl").string(), "non-finite");
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("tool_mesh_degenerate_and_open", "[tool][mesh]") {
  const auto dir = scratch_dir("degenerate");
  SECTION("degenerate triangles are dropped and counted") {
    TriangleMesh m = unit_cube();
    const int extra = static_cast<int>(m.vertices.size());
    m.vertices.push_back(Vec3(0.5, 0.5, 0.0));              // on the bottom face's diagonal
    m.triangles.push_back({0, 3, extra});                   // collinear: zero area
    m.triangles.push_back({1, 1, 5});                       // repeated vertex
    tool::write_stl_ascii((dir / "degen.stl").string(), m);
    const auto loaded = load_mesh((dir / "degen.stl").string());
    CHECK(loaded.report.input_triangles == 14);
    CHECK(loaded.report.degenerate_dropped == 2);
    CHECK(loaded.report.triangles == 12);
    CHECK(loaded.report.topology.boundary_edges == 0);
    REQUIRE(loaded.report.solid);
    CHECK(loaded.report.solid->volume == Approx(1.0).epsilon(1e-6));
    bool warned = false;
    for (const auto& w : loaded.report.warnings) warned = warned || w.find("2 degenerate") != std::string::npos;
    CHECK(warned);
  }
  SECTION("an open mesh is accepted with a warning and without mass properties") {
    TriangleMesh m = unit_cube();
    m.triangles.pop_back();  // one triangle of the +x face missing: 3 boundary edges
    tool::write_stl_binary((dir / "open.stl").string(), m);
    const auto loaded = load_mesh((dir / "open.stl").string());
    CHECK(loaded.report.triangles == 11);
    CHECK(loaded.report.topology.boundary_edges == 3);
    CHECK(loaded.report.topology.non_manifold_edges == 0);
    CHECK_FALSE(loaded.report.solid);
    bool warned = false;
    for (const auto& w : loaded.report.warnings) warned = warned || w.find("3 boundary edges") != std::string::npos;
    CHECK(warned);
  }
  SECTION("non-manifold and misoriented edges are counted") {
    TriangleMesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
    m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}};  // three fins on edge 0–1
    auto r = tool::validate_mesh(m, "fins");
    CHECK(r.topology.non_manifold_edges == 1);
    TriangleMesh c = unit_cube();
    std::swap(c.triangles[0][1], c.triangles[0][2]);  // one triangle flipped
    r = tool::validate_mesh(c, "flipped");
    CHECK(r.topology.misoriented_edges == 3);
    CHECK_FALSE(r.solid);
    CHECK(tool::orient_outward(c) == 1);
    r = tool::validate_mesh(c, "fixed");
    CHECK(r.topology.misoriented_edges == 0);
    REQUIRE(r.solid);
    CHECK(r.solid->volume == Approx(1.0));
  }
  SECTION("an inward cube is turned outward as a whole") {
    TriangleMesh c = unit_cube();
    for (auto& t : c.triangles) std::swap(t[1], t[2]);
    auto r = tool::validate_mesh(c, "inward");
    REQUIRE(r.solid);
    CHECK(r.solid->volume == Approx(-1.0));
    CHECK(tool::orient_outward(c) == 12);
    CHECK(tool::mass_properties(c, 1.0).volume == Approx(1.0));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("tool_mesh_formats_share_vertices", "[tool][mesh]") {
  const auto dir = scratch_dir("formats");
  SECTION("binary STL") {
    tool::write_stl_binary((dir / "cube.stl").string(), unit_cube());
    const auto l = load_mesh((dir / "cube.stl").string());
    CHECK(l.report.vertices == 8);  // corners joined across facets
    CHECK(l.report.topology.closed());
  }
  SECTION("ASCII STL") {
    tool::write_stl_ascii((dir / "cube.stl").string(), unit_cube());
    const auto l = load_mesh((dir / "cube.stl").string());
    CHECK(l.report.vertices == 8);
    CHECK(l.report.topology.closed());
  }
  SECTION("OBJ with quads in two groups") {
    write_text(dir / "cube.obj",
               "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
               "g bottom_and_top\nf 1 3 4 2\nf 5 6 8 7\n"
               "g sides\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    const auto l = load_mesh((dir / "cube.obj").string());
    CHECK(l.report.triangles == 12);
    CHECK(l.report.vertices == 8);  // groups welded together
    REQUIRE(l.report.solid);
    CHECK(l.report.solid->volume == Approx(1.0));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("tool_mesh_unit_scale_and_placement", "[tool][mesh]") {
  const auto dir = scratch_dir("scale");
  // A 10 × 20 × 30 mm box with its low corner at (100, 0, 0) mm.
  tool::write_stl_binary((dir / "box_mm.stl").string(), box(Vec3(100, 0, 0), Vec3(110, 20, 30)));
  MeshLoadOptions opt;
  opt.unit_scale = 0.001;
  opt.placement = Eigen::Translation3d(0, 0, -0.5) * Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ());
  opt.density = 1000.0;
  const auto l = load_mesh((dir / "box_mm.stl").string(), opt);
  // Rotation by 90° about z maps (x, y) → (−y, x): x ∈ [−0.02, 0], y ∈ [0.1, 0.11].
  CHECK(l.report.bounds.min().isApprox(Vec3(-0.020, 0.100, -0.5), 1e-9));
  CHECK(l.report.bounds.max().isApprox(Vec3(0.0, 0.110, -0.47), 1e-9));
  REQUIRE(l.report.solid);
  CHECK(l.report.solid->volume == Approx(6e-6).epsilon(1e-6));
  CHECK(l.report.solid->mass == Approx(6e-3).epsilon(1e-6));
  CHECK((l.report.solid->centroid - Vec3(-0.010, 0.105, -0.485)).norm() < 1e-9);
  // Box inertia about its centroid, with the 20 mm side now along x and 10 mm along y.
  const double m = 6e-3, a = 0.020, b = 0.010, c = 0.030;
  CHECK(l.report.solid->inertia(0, 0) == Approx(m * (b * b + c * c) / 12).epsilon(1e-5));
  CHECK(l.report.solid->inertia(1, 1) == Approx(m * (a * a + c * c) / 12).epsilon(1e-5));
  CHECK(l.report.solid->inertia(2, 2) == Approx(m * (a * a + b * b) / 12).epsilon(1e-5));
  CHECK(std::abs(l.report.solid->inertia(0, 1)) < 1e-12);
  std::filesystem::remove_all(dir);
  // Non-positive scale is refused.
  opt.unit_scale = 0.0;
  tool::write_stl_binary("/tmp/trench_tool_scale_probe.stl", unit_cube());
  CHECK_THROWS_AS(load_mesh("/tmp/trench_tool_scale_probe.stl", opt), MeshError);
  std::filesystem::remove("/tmp/trench_tool_scale_probe.stl");
}

TEST_CASE("tool_mesh_mass_properties", "[tool][mesh]") {
  SECTION("off-centre cube") {
    const auto mp = tool::mass_properties(box(Vec3(0.5, 1.5, 2.5), Vec3(1.5, 2.5, 3.5)), 7850.0);
    CHECK(mp.volume == Approx(1.0));
    CHECK(mp.mass == Approx(7850.0));
    CHECK((mp.centroid - Vec3(1, 2, 3)).norm() < 1e-12);
    CHECK((mp.inertia - Mat3::Identity() * 7850.0 / 6.0).norm() < 1e-9);
    // Parallel axis theorem for the inertia about the origin.
    const Vec3 d(1, 2, 3);
    const Mat3 steiner = 7850.0 * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    CHECK((mp.inertia_origin - (mp.inertia + steiner)).norm() < 1e-8);
  }
  SECTION("rotated brick: inertia rotates as R I Rᵀ") {
    TriangleMesh m = box(Vec3(-0.5, -1, -1.5), Vec3(0.5, 1, 1.5));
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(1.1, Vec3::UnitX()))
            .toRotationMatrix();
    for (auto& v : m.vertices) v = R * v + Vec3(0.2, -0.4, 0.7);
    const auto mp = tool::mass_properties(m, 2.0);
    const double mass = 2.0 * 6.0;
    const Mat3 body = Vec3(mass * (4 + 9) / 12, mass * (1 + 9) / 12, mass * (1 + 4) / 12).asDiagonal();
    CHECK(mp.volume == Approx(6.0));
    CHECK((mp.centroid - Vec3(0.2, -0.4, 0.7)).norm() < 1e-12);
    CHECK((mp.inertia - R * body * R.transpose()).norm() < 1e-10);
  }
}
