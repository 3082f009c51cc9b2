// Two-body impacts and single-sphere motions against closed-form results.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "dem/terms/cohesion_jkr.hpp"
#include "fixtures.hpp"

using namespace dem;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinAbs;

namespace {
// Runs a head-on impact; returns {restitution, contact duration}.
std::pair<double, double> impact(double e, double v, DampingRule rule = DampingRule::Exact) {
  Simulation s;
  auto p = fixtures::frictionless(e);
  p.damping_rule = rule;
  const double r = 1e-3;
  fixtures::two_spheres(s, r, -1e-6, v, p);
  s.params.dt = 2e-8;
  s.params.max_impact_velocity = v;
  s.initialize();
  double t_on = -1, t_off = -1;
  for (int k = 0; k < 2000000; ++k) {
    s.step();
    const bool touch = s.contact_count() > 0;
    if (touch && t_on < 0) t_on = s.time;
    if (!touch && t_on >= 0) {
      t_off = s.time;
      break;
    }
  }
  REQUIRE(t_off > 0);
  const double vrel = s.particles.v[1].x() - s.particles.v[0].x();
  // particle order can change on re-sort: take the separating speed's magnitude
  return {std::abs(vrel) / v, t_off - t_on};
}
}  // namespace

TEST_CASE("Hertz force on two overlapping spheres equals 4/3 E* sqrt(R*) delta^1.5", "[dem][two-body]") {
  for (double delta : {1e-7, 1e-6, 1e-5}) {
    Simulation s;
    fixtures::two_spheres(s, 1e-3, delta, 0.0, fixtures::frictionless(1.0));
    s.params.dt = 1e-8;
    s.initialize();
    const double Es = 1e7 / (2 * (1 - 0.09)), R = 0.5e-3;
    const double F = 4.0 / 3.0 * Es * std::sqrt(R) * std::pow(delta, 1.5);
    const int left = s.particles.x[0].x() < 0 ? 0 : 1;
    REQUIRE_THAT(-s.particles.f[left].x(), WithinRel(F, 1e-9));
    REQUIRE_THAT(s.particles.f[1 - left].x(), WithinRel(F, 1e-9));
  }
}

TEST_CASE("Coefficient of restitution recovered from a normal impact, e = 0.1 ... 1.0", "[dem][two-body]") {
  for (double e = 0.1; e <= 1.0001; e += 0.1) {
    auto [got, tc] = impact(e, 0.5);
    INFO("e asked " << e << " got " << got);
    REQUIRE_THAT(got, WithinRel(e, 0.01));
  }
  // the restitution of this law does not depend on the impact speed
  REQUIRE_THAT(impact(0.3, 0.05).first, WithinRel(0.3, 0.01));
  REQUIRE_THAT(impact(0.3, 2.0).first, WithinRel(0.3, 0.01));
}

TEST_CASE("Hertz contact duration of an elastic impact", "[dem][two-body]") {
  for (double v : {0.1, 1.0}) {
    auto [e, tc] = impact(1.0, v);
    const double Es = 1e7 / (2 * (1 - 0.09)), R = 0.5e-3;
    const double m = 2500 * 4.0 / 3.0 * std::numbers::pi * 1e-9 / 2;
    // t_c = 2.8682 (m*^2 / (R* E*^2 v))^(1/5) for F = 4/3 E* sqrt(R*) delta^1.5
    const double t_hertz = 2.8682 * std::pow(m * m / (R * Es * Es * v), 0.2);
    REQUIRE_THAT(tc, WithinRel(t_hertz, 0.005));
    REQUIRE_THAT(e, WithinRel(1.0, 1e-4));
  }
}

TEST_CASE("JKR pair pulled apart slowly separates at the critical negative overlap", "[dem][two-body][jkr]") {
  Simulation s;
  auto p = fixtures::frictionless(1.0);   // undamped: the force is the JKR curve itself
  p.surface_energy = 0.5;
  const double r = 1e-3;
  fixtures::two_spheres(s, r, 1e-7, 0.0, p);
  s.params.dt = 1e-8;
  s.initialize();
  const double R = 0.5e-3, Es = 1e7 / (2 * (1 - 0.09));
  const double dc = terms::CohesionJkr::critical_overlap(R, 0.5, Es);
  const double v = 1e-3;   // separation speed, imposed on both spheres each step
  double last_delta = 1, max_tension = 0;
  for (int k = 0; k < 2000000; ++k) {
    for (std::size_t i = 0; i < 2; ++i) s.particles.v[i] = Vec3((s.particles.x[i].x() < 0 ? -0.5 : 0.5) * v, 0, 0);
    s.step();
    if (s.contact_count() == 0) break;
    last_delta = 2 * r - (s.particles.x[1] - s.particles.x[0]).norm();
    const int left = s.particles.x[0].x() < 0 ? 0 : 1;
    max_tension = std::max(max_tension, s.particles.f[left].x());   // adhesion pulls the left sphere to +x
  }
  // the last adhering overlap is within one step's travel of -delta_c
  REQUIRE_THAT(last_delta, WithinAbs(-dc, 2 * v * s.params.dt));
  // the most tensile force seen is the pull-off force 3 pi gamma R*
  REQUIRE_THAT(max_tension, WithinRel(3 * std::numbers::pi * 0.5 * R, 1e-3));
}

TEST_CASE("Stick-slip: a sphere pushed along a plane starts to slide at F = 3.5 mu m g", "[dem][single]") {
  Simulation s;
  int a = fixtures::add_mat(s, "a");
  auto p = fixtures::frictionless(0.3);
  p.static_friction = 0.3;
  s.materials.set_interaction(a, a, p);
  const double r = 1e-3;
  Wall w;
  w.type = WallType::Plane;
  w.material = a;
  s.walls.push_back(w);
  s.particles.add(1, r, 2500, a, Vec3(0, 0, r));
  s.params.dt = 1e-6;
  const double m = s.particles.mass[0], g = 9.81;
  const double rate = 3.5 * 0.3 * m * g / 0.2;   // N/s: reaches the threshold at t = 0.2 s
  s.add_force_provider([&](Simulation& sim) {
    if (sim.time > 0.02) sim.particles.f[0].x() += rate * (sim.time - 0.02);
  });
  s.initialize();
  // Rolling without slip needs a friction force of 2/7 of the push (solid sphere); the contact
  // saturates (|F_t| = mu F_n) when the push reaches 3.5 mu m g.
  double applied_at_slip = -1, ratio_before = 0;
  while (s.time < 0.5) {
    s.step();
    const Vec3 fw = s.wall_force(0);
    const double applied = rate * std::max(0.0, s.time - 0.02);
    const double ratio = std::abs(fw.x()) / (0.3 * std::abs(fw.z()));
    if (applied > 0.1 * 3.5 * 0.3 * m * g && applied < 0.9 * 3.5 * 0.3 * m * g)
      ratio_before = std::max(ratio_before, std::abs(std::abs(fw.x()) / applied - 2.0 / 7.0));
    if (ratio >= 1 - 1e-9) {
      applied_at_slip = applied;
      break;
    }
  }
  REQUIRE(applied_at_slip > 0);
  REQUIRE(ratio_before < 0.01);   // sticking: friction = 2/7 of the push
  REQUIRE_THAT(applied_at_slip, WithinRel(3.5 * 0.3 * m * g, 0.01));
}