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

TEST_CASE("viz_contour_segments of a circle lie on it and add up to its circumference", "[viz]") {
  const auto c = viz::contour_segments([](double x, double y) { return x * x + y * y; }, -2, 2, -2, 2, 80, 80, 1.0);
  REQUIRE(c.size() > 50);
  double length = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int e = 0; e < 2; ++e) {
      const double r = std::hypot(c.x[2 * i + e], c.y[2 * i + e]);
      CHECK(std::abs(r - 1.0) < 0.01);   // linear interpolation on 0.05 cells
    }
    length += std::hypot(c.x[2 * i + 1] - c.x[2 * i], c.y[2 * i + 1] - c.y[2 * i]);
  }
  CHECK(length == Approx(2 * M_PI).epsilon(0.01));
  // a level the function does not reach has no segment; a bad range is refused
  CHECK(viz::contour_segments([](double x, double y) { return x * x + y * y; }, -2, 2, -2, 2, 20, 20, -1.0).size() == 0);
  CHECK_THROWS_AS(viz::contour_segments([](double, double) { return 0.0; }, 1, 1, 0, 1, 10, 10, 0.0), std::invalid_argument);
}

TEST_CASE("viz_contour_segments resolve a saddle by its centre value", "[viz]") {
  // f = x y on one cell [-1, 1]^2 (corners +, -, +, - about 0): the centre is exactly 0 (>= level),
  // so the "above" corners (lower left, upper right) are joined and the other two cut off.
  const auto c = viz::contour_segments([](double x, double y) { return x * y + 0.1; }, -1, 1, -1, 1, 1, 1, 0.0);
  REQUIRE(c.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const double mx = 0.5 * (c.x[2 * i] + c.x[2 * i + 1]), my = 0.5 * (c.y[2 * i] + c.y[2 * i + 1]);
    CHECK(mx * my < 0);   // each segment cuts off a corner of the lower-right or upper-left kind
  }
}

TEST_CASE("viz_plot draws points and segment series and named x ticks", "[viz]") {
  const auto dir = out_dir("plot_styles");
  viz::PlotSpec p;
  p.title = "styles";
  p.xlabel = "layer";
  p.ylabel = "value";
  viz::PlotSeries pts{"points", {1, 2, 3}, {1, 2, 3}};
  pts.style = viz::PlotSeries::Style::Points;
  pts.colour = viz::Rgb{214, 39, 40};
  pts.width = 3;
  viz::PlotSeries seg{"segments", {1, 1, 2, 2, 3, 3}, {0.5, 1.5, 1.5, 2.5, 2.5, 3.5}};
  seg.style = viz::PlotSeries::Style::Segments;
  seg.colour = viz::Rgb{44, 160, 44};
  p.series = {pts, seg};
  p.x_ticks = {{1, "surface"}, {2, "middle"}, {3, "deep"}};
  p.x_range = std::make_pair(0.5, 3.5);
  p.width = 800;
  p.height = 500;
  p.path = dir / "styles.png";
  viz::render_plot(p);
  CHECK(viz::png_count_near(p.path, {214, 39, 40}, 40) > 100);
  CHECK(viz::png_count_near(p.path, {44, 160, 44}, 40) > 100);
}

TEST_CASE("viz_bar_chart draws one bar per category and refuses a short series", "[viz]") {
  const auto dir = out_dir("bars");
  viz::BarSpec b;
  b.title = "effects";
  b.ylabel = "|t|";
  b.categories = {"X3", "X5", "X7", "X3*X5"};
  b.series = {{"|t|", {8.0, 6.0, 2.0, 0.5}, viz::Rgb{31, 119, 180}}};
  b.markers = {{viz::Marker::Orientation::Horizontal, 2.1, "p = 0.05", {}}};
  b.width = 800;
  b.height = 500;
  b.path = dir / "bars.png";
  viz::render_bar_chart(b);
  const std::size_t blue = viz::png_count_near(b.path, {31, 119, 180}, 30);
  CHECK(blue > 5000);   // bars, not a legend swatch
  b.series[0].values = {8.0, 6.0};
  CHECK_THROWS_AS(viz::render_bar_chart(b), std::invalid_argument);
  b.series[0].values = {8.0, 0.1, 0.1, 0.1};   // same axis (0 to 8), three bars nearly gone
  b.path = dir / "small.png";
  viz::render_bar_chart(b);
  CHECK(viz::png_count_near(b.path, {31, 119, 180}, 30) < blue);
}
