#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "viz_offscreen/viz.hpp"

namespace fs = std::filesystem;

namespace {

fs::path out_dir(const char* name) {
  auto d = fs::current_path() / "viz_test_output" / name;
  fs::create_directories(d);
  return d;
}

viz::PlotSpec profile_plot(const fs::path& path) {
  viz::PlotSpec p;
  p.title = "Trench profile";
  p.xlabel = "y [m]";
  p.ylabel = "z [m]";
  viz::PlotSeries measured{"simulated", {}, {}}, paper{"paper", {}, {}};
  for (int i = 0; i <= 200; ++i) {
    const double y = -0.3 + 0.6 * i / 200.0;
    measured.x.push_back(y);
    measured.y.push_back(-0.08 * std::exp(-y * y / 0.005) + 0.02 * std::exp(-std::pow(std::abs(y) - 0.15, 2) / 0.002));
  }
  for (int i = 0; i <= 30; ++i) {
    const double y = -0.3 + 0.6 * i / 30.0;
    paper.x.push_back(y);
    paper.y.push_back(-0.07 * std::exp(-y * y / 0.006));
  }
  p.series = {measured, paper};
  p.shaded_x = std::make_pair(-0.05, 0.05);
  p.markers = {{viz::Marker::Orientation::Horizontal, 0.02, "ridge height 20 mm", {}},
               {viz::Marker::Orientation::Vertical, -0.1, "trench edge", {}},
               {viz::Marker::Orientation::Vertical, 0.1, "trench edge", {}}};
  p.width = 900;
  p.height = 500;
  p.path = path;
  return p;
}

// The band is kBand (255,190,60) at alpha 90/255 over white.
constexpr viz::Rgb kBandOnWhite{255, 232, 186};

}  // namespace

TEST_CASE("viz_plot renders series, band and markers", "[viz]") {
  const auto dir = out_dir("plot");
  const auto spec = profile_plot(dir / "profile.png");
  viz::render_plot(spec);
  REQUIRE(fs::exists(spec.path));
  const auto st = viz::png_stats(spec.path);
  CHECK(st.width == 900);
  CHECK(st.height == 500);
  CHECK(st.background == viz::Rgb{255, 255, 255});
  CHECK(st.non_background_fraction > 0.02);
  CHECK(st.distinct_colours > 20);
  // First series colour (Tableau blue) and the translucent band are present.
  CHECK(viz::png_count_near(spec.path, {31, 119, 180}, 40) > 200);
  CHECK(viz::png_count_near(spec.path, kBandOnWhite, 14) > 2000);
}

TEST_CASE("viz_plot without a band has no band colour", "[viz]") {
  const auto dir = out_dir("plot_noband");
  auto spec = profile_plot(dir / "profile.png");
  spec.shaded_x.reset();
  viz::render_plot(spec);
  CHECK(viz::png_stats(spec.path).non_background_fraction > 0.02);
  CHECK(viz::png_count_near(spec.path, kBandOnWhite, 14) < 100);
}

TEST_CASE("viz_plot markers change the picture", "[viz]") {
  const auto dir = out_dir("plot_markers");
  auto with = profile_plot(dir / "with.png");
  auto without = profile_plot(dir / "without.png");
  without.markers.clear();
  viz::render_plot(with);
  viz::render_plot(without);
  // Marker 0 colour (dark grey 40,40,40) is used by nothing else but axis text.
  const auto a = viz::png_count_near(with.path, {170, 0, 60}, 30);
  const auto b = viz::png_count_near(without.path, {170, 0, 60}, 30);
  CHECK(a > 100);
  CHECK(b < 10);
}

TEST_CASE("viz_plot rejects mismatched series", "[viz]") {
  const auto dir = out_dir("plot_bad");
  auto spec = profile_plot(dir / "bad.png");
  spec.series[0].y.pop_back();
  CHECK_THROWS_AS(viz::render_plot(spec), std::invalid_argument);
  spec = profile_plot(dir / "bad.png");
  spec.shaded_x = std::make_pair(0.1, -0.1);
  CHECK_THROWS_AS(viz::render_plot(spec), std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "bad.png"));
}
