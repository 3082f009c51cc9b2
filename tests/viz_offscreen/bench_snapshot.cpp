// Times render_snapshot on a large bed: viz_snapshot_bench [particles] [width] [height] [dir]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/viz_offscreen/synthetic_bed.hpp"
#include "viz_offscreen/viz.hpp"

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 150000;
  const int w = argc > 2 ? std::atoi(argv[2]) : 1600;
  const int h = argc > 3 ? std::atoi(argv[3]) : 900;
  const std::filesystem::path dir = argc > 4 ? argv[4] : "/tmp/viz_bench";
  // A bed 3 : 1 in plan, about 25 particles deep.
  const int nz = 25;
  const int ny = std::max(1, int(std::lround(std::sqrt(n / (3.0 * nz)))));
  const int nx = std::max(1, int(n / (ny * nz)));
  auto bed = viz_test::make_bed(nx, ny, nz, 0.01);
  auto box = viz_test::make_box(0.02, bed.ly * 0.5, bed.lz);
  viz::MeshView tool{box.vertices, box.triangles, Eigen::Affine3d::Identity()};
  tool.pose.translate(Eigen::Vector3d(bed.lx * 0.5, bed.ly * 0.25, -0.5 * bed.lz));
  try {
    for (auto mode : {viz::GlyphMode::Splats, viz::GlyphMode::Spheres}) {
      for (auto cam : {viz::CameraPreset::Isometric, viz::CameraPreset::Side}) {
        viz::SnapshotSpec s;
        s.particles = {bed.position, bed.radius, {}, "", bed.velocity, bed.layer};
        s.meshes = {tool};
        s.camera = cam;
        s.glyphs = mode;
        s.width = w;
        s.height = h;
        s.title = "bench: " + std::to_string(bed.position.size()) + " particles [splats / spheres]";
        const char* mname = mode == viz::GlyphMode::Splats ? "splats" : "spheres";
        const char* cname = cam == viz::CameraPreset::Side ? "side" : "iso";
        s.path = dir / (std::string("bench_") + mname + "_" + cname + ".png");
        const auto r = viz::render_snapshot(s);
        const auto st = viz::png_stats(s.path);
        std::printf("%zu particles, %dx%d, %-7s %-4s: %.3f s  (non-background %.3f, %zu colours)\n",
                    r.particles_drawn, w, h, mname, cname, r.seconds, st.non_background_fraction,
                    st.distinct_colours);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "viz_snapshot_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
