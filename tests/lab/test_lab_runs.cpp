// Tiny lab runs: the angle of repose of a coarse cohesionless fill and its response to rolling
// friction; the platen servo during a tiny direct shear.
#include <catch2/catch.hpp>

#include <cstdio>

#include "case_io/lab_case.hpp"
#include "lab/aor.hpp"
#include "lab/shear.hpp"

namespace {
trench::cases::LabCase tiny(const char* name) {
  trench::cases::LabCase c;
  trench::cases::load_lab_case(std::string(TRENCH_SOURCE_DIR) + "/cases/lab/" + name, c);
  return c;
}
lab::AorReport aor(double rolling) {
  lab::AorSpec s = tiny("aor_tiny.toml").aor;
  s.soil.layer.soil_soil.rolling_friction = rolling;
  dem::Simulation sim;
  lab::AorReport r = lab::run_aor(s, sim);
  std::printf("aor tiny: rolling friction %.2f: %zu particles, %lld steps (fill %lld, lift %lld, rest %lld), %.1f s: "
              "angle %.2f +- %.2f deg over %d flanks, pile height %.1f mm, extent %.1f mm\n",
              rolling, r.particles, r.steps, r.steps_fill, r.steps_lift, r.steps_rest, r.wall_seconds, r.pile.angle_deg,
              r.pile.angle_std_deg, r.pile.valid_flanks, 1e3 * r.pile.height, 1e3 * r.pile.mean_extent);
  return r;
}
}  // namespace

TEST_CASE("tiny AoR: a sensible angle, higher with more rolling friction", "[lab][aor]") {
  const lab::AorReport lo = aor(0.05), hi = aor(0.4);
  CHECK(lo.particles > 300);
  CHECK(lo.cylinder_diameters_max >= 10.0);
  for (const auto* r : {&lo, &hi}) {
    CHECK(r->pile.valid_flanks >= 12);
    CHECK(r->pile.angle_deg > 15.0);
    CHECK(r->pile.angle_deg < 45.0);
    CHECK(r->ke_per_particle < r->threshold);
  }
  CHECK(hi.pile.angle_deg > lo.pile.angle_deg + 2.0);
}

TEST_CASE("tiny AoR: a fill that stands as a column is refused, not measured", "[lab][aor]") {
  // Strong cohesion for 6 mm grains (pull-off ~ 1.5 pi gamma R* = 0.35 N, 170 times a grain's
  // weight): the fill keeps the tube's shape when it is lifted, and has no angle of repose.
  lab::AorSpec s = tiny("aor_tiny.toml").aor;
  s.soil.layer.soil_soil.surface_energy = 50.0;
  dem::Simulation sim;
  CHECK_THROWS_WITH(lab::run_aor(s, sim), Catch::Contains("stood as a column") && Catch::Contains("no angle of repose"));
}

TEST_CASE("tiny shear: the servo holds the platen stress near the target while shearing", "[lab][shear]") {
  lab::ShearSpec s = tiny("shear_tiny.toml").shear;
  dem::Simulation sim;
  const lab::ShearRun r = lab::run_shear_one(s, 100e3, sim);
  std::printf("shear tiny: %zu particles (%zu lost), %zu bonds (%zu broken), %lld steps, %.1f s: I = %.2e, sigma mean "
              "%.2f kPa (rms dev %.2f %%, max dev %.2f %%), peak tau %.2f kPa at %.2f mm\n",
              r.particles, r.lost, r.bonds_formed, r.bonds_broken, r.steps, r.wall_seconds, r.inertial_number,
              r.sigma_mean / 1e3, 100 * r.sigma_rms_dev, 100 * r.sigma_max_dev, r.peak_tau / 1e3,
              1e3 * r.peak_displacement);
  CHECK(r.particles > 300);
  CHECK(r.bonds_formed > 0);
  REQUIRE(r.samples.size() > 10);
  CHECK(r.sigma_mean == Approx(100e3).epsilon(0.03));
  CHECK(r.sigma_rms_dev < 0.05);
  CHECK(r.peak_tau > 0);
  CHECK(r.samples.back().displacement == Approx(4.5e-3).epsilon(0.02));
  CHECK(r.inertial_number < 1e-3);
}
