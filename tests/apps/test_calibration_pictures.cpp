// The calibration report's pictures (apps/calibration_pictures.hpp), drawn for a pipeline run on a
// closed-form response (no DEM): every PNG is a real picture, and the contour axes are the two
// strongest factors. Renders through GLX: label viz (xvfb-run -a ctest -L viz).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "calibration/pipeline/calibrate.hpp"
#include "apps/calibration_pictures.hpp"
#include "tests/calibration/pipeline/calibration_test_plans.hpp"
#include "viz_offscreen/png_stats.hpp"

namespace fs = std::filesystem;

TEST_CASE("calibration_pictures_draw_effects_contours_and_verification", "[viz][calibration]") {
  const fs::path d = fs::temp_directory_path() / ("trench_calpics_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy_file(fs::path(TRENCH_SOURCE_DIR) / "cases/lab/aor_tiny.toml", d / "base.toml");
  std::ofstream(d / "plan.toml") << "[calibration]\ntest = \"aor\"\nbase_case = \"base.toml\"\ndesign = \"bbd\"\ncentre_points = 3\n"
                                  << "refine_steps = 1\n" << calibration_test_plans::kFactors << calibration_test_plans::kScreen
                                  << "factors = [\"X3\", \"X7\"]\n"   // the ascent's factors, whatever the screen finds
                                  << "[[calibration.targets]]\nlayer = \"surface\"\nvalue = 30.0\n"
                                  << "[[calibration.targets]]\nlayer = \"deep\"\nvalue = 34.0\n";
  const auto plan = trench::calibration_pipeline::load_calibration_plan((d / "plan.toml").string());
  // X3 strongest, then X7; X5 weak
  auto f = [](const toml::table& soil) {
    const double a = soil["rolling_friction"].value_or(0.2), b = soil["steel_static_friction"].value_or(0.4), c = soil["surface_energy"].value_or(10.0);
    return 20 + 40 * a + 2 * b + 0.6 * c + 30 * a * a;
  };
  int n = 0;
  const auto j = trench::calibration_pipeline::run_calibration(
      plan, d / "out",
      [&](const std::vector<trench::calibration_pipeline::PointJob>& jobs) {
        std::vector<trench::calibration_pipeline::PointResult> out;
        for (const auto& job : jobs) {
          const toml::table t = toml::parse(job.case_text);
          trench::calibration_pipeline::PointResult r;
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
