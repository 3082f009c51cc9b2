// The calibration report's pictures (apps/calibration_pictures.hpp), drawn for a pipeline run on a
// closed-form response (no DEM): every PNG is a real picture, and the contour axes are the two
// strongest factors. Renders through GLX: label viz (xvfb-run -a ctest -L viz).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "apps/calibrate.hpp"
#include "apps/calibration_pictures.hpp"
#include "viz_offscreen/png_stats.hpp"

namespace fs = std::filesystem;

TEST_CASE("calibration_pictures_draw_effects_contours_and_verification", "[viz][calibration]") {
  const fs::path d = fs::temp_directory_path() / ("trench_calpics_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(fs::path(TRENCH_SOURCE_DIR) / "cases/lab/aor_tiny.toml", d / "base.toml");
  std::ofstream(d / "plan.toml") << R"([calibration]
test = "aor"
base_case = "base.toml"
design = "bbd"
centre_points = 3
refine_steps = 1
[[calibration.factors]]
name = "X3"
key = "rolling_friction"
low = 0.1
high = 0.3
[[calibration.factors]]
name = "X5"
key = "steel_static_friction"
low = 0.3
high = 0.5
[[calibration.factors]]
name = "X7"
key = "surface_energy"
low = 5
high = 15
[calibration.screen]
[[calibration.screen.factors]]
name = "X1"
key = "restitution"
low = 0.2
high = 0.8
[[calibration.screen.factors]]
name = "X3"
key = "rolling_friction"
low = 0.1
high = 0.3
[[calibration.screen.factors]]
name = "X7"
key = "surface_energy"
low = 5
high = 15
[calibration.ascent]
steps = 3
[[calibration.targets]]
layer = "surface"
value = 30.0
[[calibration.targets]]
layer = "deep"
value = 34.0
)";
  const auto plan = trench::apps::load_calibration_plan((d / "plan.toml").string());
  // X3 strongest, then X7; X5 weak
  auto f = [](const toml::table& soil) {
    const double a = soil["rolling_friction"].value_or(0.2), b = soil["steel_static_friction"].value_or(0.4), c = soil["surface_energy"].value_or(10.0);
    return 20 + 40 * a + 2 * b + 0.6 * c + 30 * a * a;
  };
  int n = 0;
  const auto j = trench::apps::run_calibration(
      plan, d / "out",
      [&](const std::vector<trench::apps::PointJob>& jobs) {
        std::vector<trench::apps::PointResult> out;
        for (const auto& job : jobs) {
          const toml::table t = toml::parse(job.case_text);
          trench::apps::PointResult r;
          r.response = f(*t["lab"]["soil"].as_table()) + 0.3 * std::sin(1.7 * ++n);   // a little scatter for the ANOVA
          r.run_dir = "runs/" + job.hash;
          out.push_back(r);
        }
        return out;
      },
      trench::apps::draw_calibration_pictures);
  REQUIRE(j.contains("pictures"));
  CHECK_FALSE(j.contains("pictures_skipped"));
  const std::vector<std::string> want = {"screen.png", "ascent.png", "effects.png", "contours_surface.png", "contours_deep.png", "verification.png"};
  CHECK(j["pictures"].get<std::vector<std::string>>() == want);
  for (const auto& p : want) {
    INFO(p);
    REQUIRE(fs::exists(d / "out" / p));
    const auto st = viz::png_stats(d / "out" / p);
    CHECK(st.non_background_fraction > 0.02);
    CHECK(st.distinct_colours > 10);
  }
  // the target's contour (black, thick) is in the contour plot; the calibrated point (red) too
  CHECK(viz::png_count_near(d / "out" / "contours_surface.png", {20, 20, 20}, 25) > 300);
  CHECK(viz::png_count_near(d / "out" / "contours_surface.png", {214, 39, 40}, 40) > 30);
  fs::remove_all(d);
}
