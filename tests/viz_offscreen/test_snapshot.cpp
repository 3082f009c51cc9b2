#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tests/viz_offscreen/synthetic_bed.hpp"
#include "viz_offscreen/viz.hpp"

namespace fs = std::filesystem;

namespace {

// One folder per test case under the test's working directory (the build tree).
fs::path out_dir(const char* name) {
  auto d = fs::current_path() / "viz_test_output" / name;
  fs::create_directories(d);
  return d;
}

struct Scene {
  viz_test::Bed bed = viz_test::make_bed(30, 20, 9, 0.01);  // 5,400 particles, 0.3 × 0.2 × 0.09 m
  viz_test::BoxMesh box = viz_test::make_box(0.03, 0.08, 0.12);
  viz::MeshView tool() const {
    viz::MeshView m{box.vertices, box.triangles, Eigen::Affine3d::Identity()};
    // Stands in the middle of the bed, half buried, poking out of the surface.
    m.pose.translate(Eigen::Vector3d(0.12, 0.06, -0.05));
    return m;
  }
  viz::SnapshotSpec spec(viz::CameraPreset cam, const fs::path& path) const {
    viz::SnapshotSpec s;
    s.particles = {bed.position, bed.radius, bed.damage, "bond damage", bed.velocity, bed.layer};
    s.meshes = {tool()};
    s.camera = cam;
    s.width = 800;
    s.height = 450;
    s.title = "synthetic bed";
    s.path = path;
    return s;
  }
};

// The bed occupies the left part of the frame: the legend sits at the right edge.
viz::PixelRect scene_region(const viz::SnapshotSpec& s) {
  return {0, s.height / 12, s.width * 3 / 4, s.height - s.height / 12};
}

std::size_t layer_pixels(const viz::SnapshotSpec& s, int layer) {
  return viz::png_count_near(s.path, viz::kLayerColours[layer], 30, scene_region(s));
}

}  // namespace

TEST_CASE("viz_snapshot each camera preset draws the layered bed and the tool", "[viz]") {
  Scene scene;
  const auto dir = out_dir("presets");
  struct Case {
    viz::CameraPreset cam;
    const char* name;
    bool deep_visible;
  };
  for (const Case c : {Case{viz::CameraPreset::Side, "side", true},
                       Case{viz::CameraPreset::Top, "top", false},
                       Case{viz::CameraPreset::CrossSection, "section", true},
                       Case{viz::CameraPreset::Isometric, "iso", true}}) {
    DYNAMIC_SECTION("preset " << c.name) {
      auto spec = scene.spec(c.cam, dir / (std::string("snap_") + c.name + ".png"));
      spec.section_x0 = 0.155;
      spec.section_half_width = 0.012;
      const auto r = viz::render_snapshot(spec);
      REQUIRE(fs::exists(spec.path));
      const auto st = viz::png_stats(spec.path);
      CHECK(st.width == 800);
      CHECK(st.height == 450);
      CHECK(st.background == viz::Rgb{255, 255, 255});
      CHECK(st.non_background_fraction > 0.05);
      CHECK(st.distinct_colours > 20);
      // The surface layer is seen from everywhere; the deeper layers from every side but the top.
      CHECK(layer_pixels(spec, 0) > 500);
      if (c.deep_visible) {
        CHECK(layer_pixels(spec, 1) > 500);
        CHECK(layer_pixels(spec, 2) > 500);
      } else {
        CHECK(layer_pixels(spec, 1) < 50);
        CHECK(layer_pixels(spec, 2) < 50);
      }
      // No temporary file is left beside the picture.
      for (const auto& e : fs::directory_iterator(dir))
        CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
      if (c.cam == viz::CameraPreset::CrossSection) {
        // Grid columns at x = 0.145, 0.155, 0.165 lie within ±0.012 of x0 (jitter ±0.0005).
        CHECK(r.particles_drawn == 3u * 20u * 9u);
      } else {
        CHECK(r.particles_drawn == scene.bed.position.size());
      }
    }
  }
}

TEST_CASE("viz_snapshot the tool is drawn grey and opaque", "[viz]") {
  Scene scene;
  const auto dir = out_dir("tool");
  // Side view: the tool's −y face looks straight at the camera and the headlight, so it shows
  // its own grey. Above the surface (z > 0) nothing hides it.
  auto with_tool = scene.spec(viz::CameraPreset::Side, dir / "tool_on.png");
  viz::render_snapshot(with_tool);
  auto without = scene.spec(viz::CameraPreset::Side, dir / "tool_off.png");
  without.meshes.clear();
  viz::render_snapshot(without);
  const auto grey_on = viz::png_count_near(with_tool.path, viz::kToolGrey, 6);
  const auto grey_off = viz::png_count_near(without.path, viz::kToolGrey, 6);
  CHECK(grey_on > 1000);
  CHECK(grey_off < 20);
}

TEST_CASE("viz_snapshot continuous colouring by a scalar and by speed", "[viz]") {
  Scene scene;
  const auto dir = out_dir("colour");
  auto spec = scene.spec(viz::CameraPreset::Side, dir / "damage.png");
  spec.colour_by = viz::ColourBy::Scalar;
  spec.colour_map = viz::ColourMap::Inferno;
  spec.scalar_range = std::make_pair(0.0, 1.0);
  viz::render_snapshot(spec);
  const auto st = viz::png_stats(spec.path);
  CHECK(st.non_background_fraction > 0.05);
  // Damage runs 0 → 1 along x: both ends of the map appear on the bed (the scalar bar, at
  // x > 0.88 W, is left out of the region).
  const viz::PixelRect region{0, spec.height / 12, spec.width * 87 / 100, spec.height};
  CHECK(viz::png_count_near(spec.path, viz::map_colour(viz::ColourMap::Inferno, 0.05), 30, region) > 100);
  CHECK(viz::png_count_near(spec.path, viz::map_colour(viz::ColourMap::Inferno, 0.85), 30, region) > 100);
  // ... and no layer colours.
  CHECK(layer_pixels(spec, 1) < 50);

  auto speed = scene.spec(viz::CameraPreset::Top, dir / "speed.png");
  speed.colour_by = viz::ColourBy::Speed;
  speed.colour_map = viz::ColourMap::Viridis;
  const auto r = viz::render_snapshot(speed);
  CHECK(r.particles_drawn == scene.bed.position.size());
  CHECK(viz::png_stats(speed.path).non_background_fraction > 0.05);
  CHECK(viz::png_count_near(speed.path, viz::map_colour(viz::ColourMap::Viridis, 0.9), 30,
                            scene_region(speed)) > 100);
}

TEST_CASE("viz_snapshot splats and spheres give the same picture content", "[viz]") {
  Scene scene;
  const auto dir = out_dir("glyphs");
  auto a = scene.spec(viz::CameraPreset::Isometric, dir / "spheres.png");
  a.glyphs = viz::GlyphMode::Spheres;
  auto b = scene.spec(viz::CameraPreset::Isometric, dir / "splats.png");
  b.glyphs = viz::GlyphMode::Splats;
  CHECK(viz::render_snapshot(a).glyphs_used == viz::GlyphMode::Spheres);
  CHECK(viz::render_snapshot(b).glyphs_used == viz::GlyphMode::Splats);
  const double fa = viz::png_stats(a.path).non_background_fraction;
  const double fb = viz::png_stats(b.path).non_background_fraction;
  CHECK(fa > 0.05);
  CHECK(fb == Approx(fa).epsilon(0.15));
  for (int layer = 0; layer < 3; ++layer) CHECK(layer_pixels(b, layer) > 500);
}

TEST_CASE("viz_snapshot rejects inconsistent input", "[viz]") {
  Scene scene;
  const auto dir = out_dir("bad");
  auto spec = scene.spec(viz::CameraPreset::Side, dir / "bad.png");
  std::vector<double> short_radius(scene.bed.radius.begin(), scene.bed.radius.end() - 1);
  spec.particles.radius = short_radius;
  CHECK_THROWS_AS(viz::render_snapshot(spec), std::invalid_argument);
  spec = scene.spec(viz::CameraPreset::Side, dir / "bad.png");
  spec.particles.layer = {};
  CHECK_THROWS_AS(viz::render_snapshot(spec), std::invalid_argument);
  spec = scene.spec(viz::CameraPreset::Side, dir / "bad.png");
  std::vector<std::array<int, 3>> bad_tri{{0, 1, 99}};
  spec.meshes[0].triangles = bad_tri;
  CHECK_THROWS_AS(viz::render_snapshot(spec), std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "bad.png"));
}

TEST_CASE("viz_snapshot_large 150k particles at 1600x900", "[viz][large]") {
  // 60 × 40 × 63 = 151,200 particles.
  const auto bed = viz_test::make_bed(60, 40, 63, 0.005);
  viz::SnapshotSpec s;
  s.particles = {bed.position, bed.radius, {}, "", bed.velocity, bed.layer};
  s.camera = viz::CameraPreset::Isometric;
  s.width = 1600;
  s.height = 900;
  s.path = out_dir("large") / "large.png";
  const auto r = viz::render_snapshot(s);
  CHECK(r.particles_drawn == 151200u);
  CHECK(r.glyphs_used == viz::GlyphMode::Splats);
  WARN("150k-particle snapshot at 1600x900: " << r.seconds << " s");
  CHECK(r.seconds < 30.0);  // a few seconds with Mesa llvmpipe; generous for a loaded CI host
  const auto st = viz::png_stats(s.path);
  CHECK(st.width == 1600);
  CHECK(st.non_background_fraction > 0.1);
}
