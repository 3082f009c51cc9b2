// The calibration report's pictures (apps/calibration_pictures.hpp), drawn for a pipeline run on a
// closed-form response (no DEM): every PNG is a real picture, and the contour axes are the two
// strongest factors. Renders through GLX: label viz (xvfb-run -a ctest -L viz).
#include <catch2/catch.hpp>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <sstream>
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

TEST_CASE("calibration_pictures_draw_the_envelope_of_an_envelope_calibration", "[viz][calibration]") {
  const fs::path d = fs::temp_directory_path() / ("trench_calpics_env_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  calibration_test_plans::write_envelope_base_case(d);
  std::ofstream(d / "plan.toml") << "[calibration]\ntest = \"shear\"\nbase_case = \"base.toml\"\ndesign = \"ccd\"\ncentre_points = 2\n"
                                    "envelope_kPa = [25, 50, 100, 200]\nverify_replicates = 3\n"
                                    "[[calibration.factors]]\nname = \"X9\"\nkey = \"static_friction\"\nlow = 0.4\nhigh = 0.8\n"
                                    "[[calibration.factors]]\nname = \"X15\"\nkey = \"bond_shear_strength\"\nlow = 3e4\nhigh = 1.2e5\n"
                                    "[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 30\n"
                                    "[[calibration.targets]]\nlayer = \"deep\"\ncohesion_kPa = 12\nfriction_angle_deg = 25\n";
  const auto plan = trench::calibration_pipeline::load_calibration_plan((d / "plan.toml").string());
  int n = 0;
  const auto j = trench::calibration_pipeline::run_calibration(
      plan, d / "out",
      [&](const std::vector<trench::calibration_pipeline::PointJob>& jobs) {
        std::vector<trench::calibration_pipeline::PointResult> out;
        for (const auto& job : jobs) {
          const toml::table t = toml::parse(job.case_text);
          const toml::table& soil = *t["lab"]["soil"].as_table();
          const double mu = soil["static_friction"].value_or(0.6), b = soil["bond_shear_strength"].value_or(7.5e4);
          trench::calibration_pipeline::PointResult r;
          for (double s : {25.0, 50.0, 100.0, 200.0})
            r.responses.push_back(2 + 1e-4 * b + s * (0.2 + 0.5 * mu + 0.1 * mu * mu) + 0.5 * std::sin(1.3 * ++n));
          r.response = std::nan("");
          r.run_dir = "runs/" + job.hash;
          out.push_back(r);
        }
        return out;
      },
      trench::apps::draw_calibration_pictures);
  REQUIRE(j.contains("pictures"));
  CHECK_FALSE(j.contains("pictures_skipped"));
  CHECK(j["pictures"].get<std::vector<std::string>>() == std::vector<std::string>{"envelope.png"});
  REQUIRE(fs::exists(d / "out" / "envelope.png"));
  const auto st = viz::png_stats(d / "out" / "envelope.png");
  CHECK(st.non_background_fraction > 0.02);
  CHECK(st.distinct_colours > 10);
  // the two layers' colours (their target lines and DEM points) are both drawn
  CHECK(viz::png_count_near(d / "out" / "envelope.png", {170, 0, 60}, 30) > 100);
  CHECK(viz::png_count_near(d / "out" / "envelope.png", {0, 110, 60}, 30) > 100);
  std::ifstream rf(d / "out" / "REPORT.md");
  std::stringstream rs;
  rs << rf.rdbuf();
  CHECK_THAT(rs.str(), Catch::Contains("![envelope.png](envelope.png)"));
  fs::remove_all(d);
}
