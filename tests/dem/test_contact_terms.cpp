// Closed-form checks of the single contact terms (dem/terms/).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "dem/contact_law.hpp"
#include "dem/fast_math.hpp"
#include "fixtures.hpp"

using namespace dem;
using Catch::Matchers::WithinRel;
constexpr double pi = std::numbers::pi;

namespace {
ContactLaw law_of(double E, double nu, const InteractionParams& p) {
  MaterialTable t;
  Material m{"m", 2500, E, 0, nu};
  int a = t.add_material(m);
  t.set_interaction(a, a, p);
  return t.law(a, a);
}
}  // namespace

TEST_CASE("Hertz normal force, stiffness and contact radius", "[dem][terms]") {
  auto L = law_of(1e7, 0.3, fixtures::frictionless());
  const double Estar = 1e7 / (2 * (1 - 0.09));
  REQUIRE_THAT(L.E_star, WithinRel(Estar, 1e-14));
  ContactGeometry g{};
  g.R = 0.5e-3;
  for (double d : {1e-8, 1e-6, 3e-5}) {
    g.delta = d;
    auto r = terms::NormalHertz::normal(g, L);
    REQUIRE_THAT(r.f_elastic, WithinRel(4.0 / 3.0 * Estar * std::sqrt(g.R) * std::pow(d, 1.5), 1e-13));
    REQUIRE_THAT(r.S_n, WithinRel(2 * Estar * std::sqrt(g.R * d), 1e-13));
  }
  g.delta = -1e-9;
  REQUIRE(terms::NormalHertz::normal(g, L).f_elastic == 0.0);
}

TEST_CASE("JKR V2: pull-off force, critical overlap and the contact-radius solve", "[dem][terms][jkr]") {
  using J = terms::CohesionJkr;
  for (double gamma : {0.05, 0.5, 10.0})
    for (double R : {0.25e-3, 1.25e-3}) {
      const double E = 1.4e7;
      const double w = 2 * gamma;
      // contact radius solve is the inverse of delta(a), on the stable branch
      const double ac = std::cbrt(pi * w * R * R / (8 * E));
      for (double a : {1.0001 * ac, 1.5 * ac, 3 * ac, 30 * ac}) {
        const double d = a * a / R - std::sqrt(2 * pi * w * a / E);
        REQUIRE_THAT(J::contact_radius(d, R, gamma, E), WithinRel(a, 1e-10));
      }
      // critical negative overlap, paper Eq. (1): end of the stable branch
      const double dc = J::critical_overlap(R, gamma, E);
      REQUIRE_THAT(dc, WithinRel(std::cbrt(27 * pi * pi * R * gamma * gamma / (16 * E * E)), 1e-14));
      const double d_end = ac * ac / R - std::sqrt(2 * pi * w * ac / E);
      REQUIRE_THAT(-d_end, WithinRel(dc, 1e-6));
      // pull-off force: the most negative force along the branch equals 3 pi gamma R (Eq. (2));
      // golden-section search over the overlap
      auto F = [&](double d) { return J::force(J::contact_radius(d, R, gamma, E), R, gamma, E); };
      double lo = -dc, hi = 0.0;
      const double gr = (std::sqrt(5.0) - 1) / 2;
      for (int it = 0; it < 200; ++it) {
        double m1 = hi - gr * (hi - lo), m2 = lo + gr * (hi - lo);
        if (F(m1) < F(m2)) hi = m2; else lo = m1;
      }
      REQUIRE_THAT(-F(0.5 * (lo + hi)), WithinRel(J::pull_off_force(R, gamma), 1e-6));
      REQUIRE_THAT(J::pull_off_force(R, gamma), WithinRel(3 * pi * gamma * R, 1e-15));
      // the kernel's closed-form solve with the pair's precomputed constants agrees with the
      // Newton reference along the whole stable branch, into the Hertz limit
      InteractionParams ip = fixtures::frictionless();
      ip.surface_energy = gamma;
      MaterialTable t;
      const double nu = 0.3, Ey = E * 2 * (1 - nu * nu);   // E* of two equal materials = E / (2 (1 - nu^2))
      int m = t.add_material(Material{"m", 2500, Ey, 0, nu});
      t.set_interaction(m, m, ip);
      REQUIRE_THAT(t.law(m, m).E_star, WithinRel(E, 1e-12));
      for (double d : {-0.99 * dc, -0.9 * dc, -0.3 * dc, 0.0, 1e-3 * dc, 2 * dc, 50 * dc, 1e4 * dc})
        REQUIRE_THAT(J::contact_radius_closed(d, R, t.law(m, m).jkr_c), WithinRel(J::contact_radius(d, R, gamma, E), 1e-10));
      // and it inverts delta(a) directly
      for (double a : {1.01 * ac, 2 * ac, 100 * ac}) {
        const double d = a * a / R - std::sqrt(2 * pi * w * a / E);
        REQUIRE_THAT(J::contact_radius_closed(d, R, t.law(m, m).jkr_c), WithinRel(a, 1e-11));
      }
      // at delta_c the force is 5/9 of the pull-off force (displacement-controlled separation)
      REQUIRE_THAT(-F(-dc * (1 - 1e-9)), WithinRel(5.0 / 9.0 * J::pull_off_force(R, gamma), 1e-3));
    }
}

TEST_CASE("JKR V2 hysteresis: forms at contact on approach, breaks at -delta_c", "[dem][terms][jkr]") {
  InteractionParams p = fixtures::frictionless();
  p.surface_energy = 0.5;
  auto L = law_of(1e7, 0.3, p);
  ContactGeometry g{};
  g.R = 0.5e-3;
  g.n = Vec3::UnitX();
  const double dc = terms::CohesionJkr::critical_overlap(g.R, 0.5, L.E_star);
  unsigned char flags = 0;
  NormalResult r;
  g.delta = -0.5 * dc;   // approaching, not yet touching: no force
  REQUIRE_FALSE(terms::CohesionJkr::normal(g, L, flags, r));
  g.delta = 0;           // touches: contact established, adhesive force at zero overlap
  REQUIRE(terms::CohesionJkr::normal(g, L, flags, r));
  REQUIRE(r.f_elastic < 0);
  g.delta = -dc * (1 - 1e-7);   // pulled apart to just before delta_c: still adhering
  REQUIRE(terms::CohesionJkr::normal(g, L, flags, r));
  REQUIRE(r.f_elastic < 0);
  REQUIRE(r.friction_load >= 0);
  g.delta = -dc * (1 + 1e-7);   // beyond: separated for good
  REQUIRE_FALSE(terms::CohesionJkr::normal(g, L, flags, r));
  g.delta = -0.5 * dc;
  REQUIRE_FALSE(terms::CohesionJkr::normal(g, L, flags, r));
}

TEST_CASE("Mindlin tangential stiffness and the Coulomb cap", "[dem][terms]") {
  InteractionParams p = fixtures::frictionless(1.0);
  p.static_friction = 0.4;
  auto L = law_of(1e7, 0.3, p);
  const double G = 1e7 / (2 * 1.3);
  REQUIRE_THAT(L.G_star, WithinRel(G / (2 * (2 - 0.3)), 1e-14));
  ContactGeometry g{};
  g.R = 0.5e-3;
  g.delta = 1e-5;
  g.m = 1e-5;
  g.n = Vec3::UnitZ();
  g.vt = Vec3(1e-3, 0, 0);
  g.dt = 1e-6;
  auto nr = terms::NormalHertz::normal(g, L);
  const double St = 8 * L.G_star * std::sqrt(g.R * g.delta);
  Vec3 xi = Vec3::Zero();
  bool slipped = false;
  for (int k = 1; k <= 4000; ++k) {
    Vec3 ft = terms::TangentialMindlin::force(g, L, nr, xi);
    const double expect = St * k * 1e-9;
    if (expect < 0.4 * nr.f_elastic) {
      REQUIRE_THAT(-ft.x(), WithinRel(expect, 1e-10));   // stick: linear spring 8 G* a
    } else {
      REQUIRE_THAT(ft.norm(), WithinRel(0.4 * nr.f_elastic, 1e-12));   // slip: mu F_n
      slipped = true;
    }
  }
  REQUIRE(slipped);
  // the spring turns with the contact plane, keeping its length
  Vec3 before = xi;
  g.n = Vec3(0, std::sin(0.1), std::cos(0.1));
  g.vt.setZero();
  terms::TangentialMindlin::force(g, L, nr, xi);
  REQUIRE(std::abs(xi.dot(g.n)) < 1e-18);
  REQUIRE_THAT(xi.norm(), WithinRel(before.norm(), 1e-12));
}

TEST_CASE("Elastic-plastic rolling: spring stiffness and limiting torque", "[dem][terms][rolling]") {
  InteractionParams p = fixtures::frictionless(1.0);
  p.rolling_friction = 0.2;
  p.rolling_model = RollingModel::ElasticPlastic;
  p.rolling_damping = 0.0;
  auto L = law_of(1e7, 0.3, p);
  ContactGeometry g{};
  g.R = 0.5e-3;
  g.delta = 1e-5;
  g.n = Vec3::UnitZ();
  g.dt = 1e-6;
  g.I_roll = 1e-12;
  g.li = g.lj = 1e-3;
  g.w_roll = Vec3(0, 1.0, 0);
  auto nr = terms::NormalHertz::normal(g, L);
  const double kr = 2.25 * nr.S_n * 0.04 * g.R * g.R;
  const double mmax = 0.2 * g.R * nr.f_elastic;
  Vec3 Mk = Vec3::Zero();
  for (int k = 1; k < 100000; ++k) {
    ContactOutput out;
    terms::RollingEpsd::torque(g, L, nr, Mk, out);
    const double theta = k * 1e-6;
    if (kr * theta < mmax * (1 - 1e-9)) {
      REQUIRE_THAT(-out.torque_i.y(), WithinRel(kr * theta, 1e-9));
    } else {
      REQUIRE_THAT(out.torque_i.norm(), WithinRel(mmax, 1e-12));
      REQUIRE_THAT(out.torque_j.y(), WithinRel(mmax, 1e-12));
      break;
    }
  }
}

TEST_CASE("Damping rules: EDEM's beta formula and the exact-restitution beta", "[dem][terms]") {
  for (double e : {0.1, 0.3, 0.5, 0.9}) {
    const double l = std::log(e);
    REQUIRE_THAT(damping_beta(e, DampingRule::Edem), WithinRel(-l / std::sqrt(l * l + pi * pi), 1e-14));
    const double b = damping_beta(e, DampingRule::Exact);
    REQUIRE_THAT(terms::DampingTsuji::impact_restitution(b), WithinRel(e, 1e-6));
  }
  // EDEM's formula gives a larger restitution than asked for with a Hertz spring
  REQUIRE(terms::DampingTsuji::impact_restitution(damping_beta(0.1, DampingRule::Edem)) > 0.2);
  REQUIRE(damping_beta(1.0, DampingRule::Exact) == 0.0);
}

TEST_CASE("inv_cbrt_positive agrees with 1/std::cbrt to 2e-15 over 35 decades", "[dem][terms][jkr]") {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> dec(-30.0, 5.0);
  double worst = 0;
  for (int k = 0; k < 2000000; ++k) {
    const double x = std::pow(10.0, dec(gen));
    const double ref = 1.0 / std::cbrt(x);
    worst = std::max(worst, std::abs(inv_cbrt_positive(x) - ref) / ref);
  }
  REQUIRE(worst < 2e-15);
  REQUIRE(inv_cbrt_positive(0.125) == Approx(2.0).epsilon(1e-15));
}

TEST_CASE("JKR V2: the tracked contact-radius solve follows the closed form", "[dem][terms][jkr]") {
  using J = terms::CohesionJkr;
  const double R = 0.625e-3, E = 1.43e6, gamma = 0.25;
  const double c = 2.0 * std::sqrt(pi * gamma / E);
  const double dc = J::critical_overlap(R, gamma, E);
  // a contact loaded and unloaded along a smooth path, with small and large steps, down to 0.99 dc
  std::vector<double> path;
  for (int k = 0; k <= 4000; ++k) path.push_back(-0.99 * dc + (30 * dc) * 0.5 * (1 - std::cos(2 * pi * k / 4000.0)));
  for (double d : {5 * dc, -0.5 * dc, 40 * dc, 0.0, -0.98 * dc}) path.push_back(d);   // jumps: closed-form fall-back
  float s = 0;
  double worst = 0;
  for (double d : path) {
    const double a = J::contact_radius_tracked(d, R, c, s);
    const double ref = J::contact_radius_closed(d, R, c);
    worst = std::max(worst, std::abs(a - ref) / ref);
    REQUIRE(s > 0);
  }
  INFO("worst relative difference " << worst);
  REQUIRE(worst < 1e-10);
}
