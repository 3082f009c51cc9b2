// The diagnosis pictures (apps/diagnose_pictures.hpp): the running mean and its window in closed
// form, and the four PNGs drawn from a synthetic recording and diagnosis (not blank, the REPORT.md
// section lists them).
#include "apps/diagnose_pictures.hpp"

#include <catch2/catch.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "viz_offscreen/display.hpp"
#include "viz_offscreen/png_stats.hpp"

namespace fs = std::filesystem;
using Catch::Contains;

TEST_CASE("diagnose pictures: running mean and correlation window", "[apps][diagnose]") {
  const std::vector<double> y = {1, 2, 3, 4, 5};
  const auto m3 = trench::apps::running_mean(y, 3);
  REQUIRE(m3.size() == 5);
  CHECK(m3[0] == Approx(1.5));   // shortened at the ends: (1 + 2) / 2
  CHECK(m3[2] == Approx(3));
  CHECK(m3[4] == Approx(4.5));
  CHECK(trench::apps::running_mean(y, 1) == y);
  CHECK(trench::apps::running_mean(y, 0) == y);
  CHECK(trench::apps::running_mean({}, 5).empty());
  const auto m4 = trench::apps::running_mean(y, 4);   // samples i-2 .. i+1
  CHECK(m4[2] == Approx((1 + 2 + 3 + 4) / 4.0));
  CHECK(trench::apps::correlation_window(0.0) == 1);
  CHECK(trench::apps::correlation_window(0.5) == 3);     // (1 + 0.5) / (1 - 0.5)
  CHECK(trench::apps::correlation_window(0.9) == 19);
  CHECK(trench::apps::correlation_window(0.999) == 99);  // capped at rho = 0.98
  CHECK(trench::apps::correlation_window(NAN) == 1);
}

TEST_CASE("diagnose pictures: the four PNGs from a synthetic diagnosis", "[apps][diagnose][viz]") {
  std::string why;
  if (!viz::display_available(&why)) FAIL("needs an X display (run under xvfb-run -a): " << why);
  diagnosis::Recording rec;
  rec.conditions.name = "synthetic";
  rec.conditions.depth = 0.05;
  rec.conditions.nominal_speed = 1.39;
  rec.conditions.bin_length = 0.3;
  rec.conditions.zone_x0 = 0.05;
  rec.conditions.zone_x1 = 0.25;
  rec.conditions.stations = {0.1, 0.2};
  diagnosis::Diagnosis d;
  for (int i = 0; i <= 300; ++i) {
    const double x = 0.001 * i;
    const double bump = x > 0.1 && x < 0.2 ? 40.0 : 0.0;   // a stronger patch
    rec.force.x.push_back(x);
    rec.force.t.push_back(x / 1.39);
    rec.force.fx.push_back(60 + bump + 10 * std::sin(300 * x));
    rec.force.fz.push_back(10);
    d.base.force.x.push_back(x);
    d.base.force.fx.push_back(60 + 10 * std::sin(250 * x));
    d.base.force.fz.push_back(10);
    d.final_model.force.x.push_back(x);
    d.final_model.force.fx.push_back(60 + 0.95 * bump + 10 * std::sin(250 * x));
    d.final_model.force.fz.push_back(10);
  }
  for (double sx : rec.conditions.stations) {
    diagnosis::StationProfile r, b, f;
    r.station_x = b.station_x = f.station_x = sx;
    for (int k = 0; k <= 40; ++k) {
      const double y = -0.1 + 0.005 * k;
      const double trench = std::abs(y) < 0.04 ? -0.05 : 0.01;
      r.y.push_back(y);
      r.z.push_back(trench);
      b.y.push_back(y);
      b.z.push_back(0.6 * trench);
      f.y.push_back(y);
      f.z.push_back(0.97 * trench);
    }
    rec.profiles.push_back(r);
    d.base.profiles.push_back(b);
    d.final_model.profiles.push_back(f);
  }
  diagnosis::Region reg;
  reg.from = 0.1;
  reg.to = 0.2;
  reg.mean_residual = 40;
  reg.significant = true;
  d.located_base.force.regions.push_back(reg);
  diagnosis::AcceptedEffect a;
  a.setting.name = "patch";
  d.accepted.push_back(a);
  d.sigma_force = 10;
  d.rho_force = 0.8;
  d.sigma_profile = 0.002;

  const fs::path dir = fs::temp_directory_path() / ("trench_diag_pics_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const trench::apps::DiagnosisPictures p = trench::apps::draw_diagnosis_pictures(dir, rec, d);
  INFO(p.skipped);
  CHECK(p.skipped.empty());
  REQUIRE(p.files == std::vector<std::string>{"draft.png", "draft_residual.png", "profile.png", "profile_residual.png"});
  for (const auto& f : p.files) {
    const viz::PngStats s = viz::png_stats(dir / f);
    INFO(f);
    CHECK(s.width == 1200);
    CHECK(s.height == 700);
    CHECK(s.distinct_colours > 20);
    CHECK(s.non_background_fraction > 0.01);
  }
  const std::string md = trench::apps::diagnosis_pictures_md(p);
  CHECK_THAT(md, Contains("![draft.png](draft.png)"));
  CHECK_THAT(md, Contains("![profile_residual.png](profile_residual.png)"));
  trench::apps::DiagnosisPictures none;
  none.skipped = "--no-pictures";
  CHECK_THAT(trench::apps::diagnosis_pictures_md(none), Contains("None: --no-pictures"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}
