// The refinement's rules (calibration/refinement.hpp) on hand-made steps: the bias correction,
// the line through the steps, its fallbacks, and the pooled solution with its common slope.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "calibration/refinement.hpp"

TEST_CASE("refinement_next_model_target_bias_line_and_fallback", "[calibration]") {
  using calibration::next_model_target;
  CHECK_THROWS_AS(next_model_target({}, 10), std::invalid_argument);
  auto r = next_model_target({{10, 12, 0.5}}, 10);   // one step: bias correction
  CHECK(r.model_target == Approx(8));
  CHECK(r.rule == "bias correction");
  r = next_model_target({{10, 12, 0.1}, {8, 9, 0.1}}, 10);   // slope 1.5 through (10, 12), (8, 9), known to 0.07
  CHECK(r.slope == Approx(1.5));
  CHECK(r.slope_se == Approx(std::sqrt(0.02) / 2));
  CHECK(r.model_target == Approx(8 + 1.0 / 1.5));
  CHECK_THAT(r.rule, Catch::Contains("line through 2 steps"));
  // the same means with standard errors of 1: the slope is 1.5 +- 0.7, not known to 25 %
  r = next_model_target({{10, 12, 1.0}, {8, 9, 1.0}}, 10);
  CHECK(r.model_target == Approx(8 + (10 - 9)));
  CHECK_THAT(r.rule, Catch::Contains("not known to 25 %"));
  r = next_model_target({{10, 12, 0.1}, {8, 14, 0.1}}, 10);   // a negative slope: bias correction from the last step
  CHECK(r.model_target == Approx(8 + (10 - 14)));
  CHECK_THAT(r.rule, Catch::Contains("outside [0.2, 5]"));
  r = next_model_target({{10, 12, 0.1}, {10, 11, 0.1}}, 10);   // no spread in the fit's target: bias correction
  CHECK(r.model_target == Approx(10 + (10 - 11)));
  // weights: the precise points decide the line, an imprecise outlier hardly moves it
  r = next_model_target({{10, 12, 0.1}, {8, 9, 0.1}, {9, 20, 10.0}}, 10);
  CHECK(r.slope == Approx(1.5).epsilon(0.02));
}

TEST_CASE("refinement_pooled_uses_every_step_not_the_closest", "[calibration]") {
  using calibration::pooled_model_targets;
  // DEM = 60 + 2 (fit - 63) exactly at four steps, each known to 0.1: the layer's own line has
  // slope 2 and is solved for 63.33 at 63.165, whichever step happened to read closest.
  const std::vector<calibration::RefinePoint> one = {{63.0, 60.0, 0.1}, {64.0, 62.0, 0.1}, {63.5, 61.0, 0.1}, {62.5, 59.0, 0.1}};
  const auto r = pooled_model_targets({one}, {63.33});
  REQUIRE(r.size() == 1);
  CHECK(r[0].slope == Approx(2));
  CHECK(r[0].model_target == Approx(63 + 3.33 / 2));
  CHECK_THAT(r[0].rule, Catch::Contains("the line of this layer's 4 steps"));
  CHECK_THROWS_AS(pooled_model_targets({one}, {1.0, 2.0}), std::invalid_argument);
  CHECK_THROWS_AS(pooled_model_targets({{}}, {1.0}), std::invalid_argument);
}

TEST_CASE("refinement_pooled_borrows_the_common_slope_when_a_layer_cannot_tell_its_own", "[calibration]") {
  using calibration::pooled_model_targets;
  // Layer A's steps lie close together against their noise (its own slope is not known to 25 %);
  // layer B's spread widely on slope 1.5. Both lines have slope 1.5 exactly, so the common slope is
  // 1.5 and A is solved on it through its weighted mean: fit 10.05, DEM 12.075.
  const std::vector<calibration::RefinePoint> a = {{10.0, 12.0, 0.5}, {10.1, 12.15, 0.5}};
  const std::vector<calibration::RefinePoint> b = {{20.0, 30.0, 0.1}, {24.0, 36.0, 0.1}, {22.0, 33.0, 0.1}};
  const auto r = pooled_model_targets({a, b}, {12.5, 33.0});
  REQUIRE(r.size() == 2);
  CHECK(r[0].slope == Approx(1.5));
  CHECK(r[0].model_target == Approx(10.05 + (12.5 - 12.075) / 1.5));
  CHECK_THAT(r[0].rule, Catch::Contains("the slope common to the 2 layers") && Catch::Contains("not known to 25 %"));
  CHECK(r[1].model_target == Approx(22.0));
  CHECK_THAT(r[1].rule, Catch::Contains("the line of this layer's 3 steps"));
  // the common slope no better known (B's steps as noisy and close as A's): slope 1 through the mean
  const std::vector<calibration::RefinePoint> b2 = {{20.0, 30.0, 0.5}, {20.1, 30.15, 0.5}};
  const auto q = pooled_model_targets({a, b2}, {12.5, 30.0});
  CHECK(q[0].slope == Approx(1));
  CHECK(q[0].model_target == Approx(10.05 + (12.5 - 12.075)));
  CHECK_THAT(q[0].rule, Catch::Contains("pooled bias correction"));
  // a single step: nothing spreads, the bias correction of that step
  const auto s = pooled_model_targets({{{10.0, 12.0, 0.5}}}, {10.0});
  CHECK(s[0].model_target == Approx(8));
  CHECK_THAT(s[0].rule, Catch::Contains("do not spread"));
}
