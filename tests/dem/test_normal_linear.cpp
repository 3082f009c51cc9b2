// The linear spring-dashpot normal law (dem/terms/normal_linear.hpp), the worked example of
// docs/adding_a_term.md: a head-on impact of two spheres in the Simulation against the damped
// oscillator's closed form, t_c = pi / omega_d and e = exp(-c pi / (2 m* omega_d)).
#include <catch2/catch.hpp>

#include <cmath>
#include <iomanip>
#include <numbers>

#include "dem/terms/normal_linear.hpp"
#include "dem/terms/registry.hpp"
#include "fixtures.hpp"

using namespace dem;

namespace {

constexpr double kR = 1e-3, kRho = 2500, kK = 1e4;   // m, kg/m^3, N/m

struct Impact {
  double restitution, duration, dt;
};

// Two equal spheres approaching at v; the contact's duration and the rebound's restitution.
Impact impact(double e, double v, double dt) {
  Simulation s;
  InteractionParams p = fixtures::frictionless(e);
  p.normal_model = NormalModel::LinearSpringDashpot;
  p.normal_stiffness = kK;
  fixtures::two_spheres(s, kR, -1e-6, v, p, {1e7, 0.3, kRho});
  s.params.dt = dt;
  s.params.max_impact_velocity = v;
  s.initialize();
  long on = -1, off = -1;
  for (long k = 1; k < 10000000; ++k) {
    s.step();
    const bool touch = s.contact_count() > 0;
    if (touch && on < 0) on = k;
    if (!touch && on >= 0) {
      off = k;
      break;
    }
  }
  REQUIRE(off > 0);
  const double vrel = s.particles.v[1].x() - s.particles.v[0].x();
  return {std::abs(vrel) / v, (off - on) * dt, dt};
}

struct ClosedForm {
  double duration, restitution;
};
// The damped oscillator of the pair, from k_n, m* and c = 2 zeta sqrt(m* k_n).
ClosedForm closed_form(double e) {
  const double m = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const double ms = m / 2;
  const double c = 2 * terms::NormalLinearSpringDashpot::damping_ratio(e) * std::sqrt(ms * kK);
  const double wd = std::sqrt(kK / ms - (c / (2 * ms)) * (c / (2 * ms)));
  return {std::numbers::pi / wd, std::exp(-c * std::numbers::pi / (2 * ms * wd))};
}

}  // namespace

TEST_CASE("linear spring-dashpot: the damping ratio gives the asked restitution in closed form", "[dem][terms][linear]") {
  for (double e : {0.05, 0.3, 0.5, 0.9, 1.0}) CHECK_THAT(closed_form(e).restitution, Catch::Matchers::WithinRel(e, 1e-12));
}

TEST_CASE("linear spring-dashpot: a head-on impact lasts pi / omega_d and rebounds with e", "[dem][two-body][linear]") {
  for (double e : {0.3, 0.7, 1.0})
    for (double v : {0.05, 1.0}) {
      const ClosedForm cf = closed_form(e);
      const double dt = cf.duration / 20000;
      const Impact got = impact(e, v, dt);
      INFO(std::setprecision(10) << "e " << e << " v " << v << ": t_c measured " << got.duration << " s, closed form " << cf.duration
                << " s; restitution measured " << got.restitution << ", closed form " << cf.restitution);
      // the contact is counted in whole steps: on and off each within one step
      CHECK(std::abs(got.duration - cf.duration) <= 2 * dt);
      CHECK_THAT(got.restitution, Catch::Matchers::WithinRel(cf.restitution, 2e-4));
    }
}

TEST_CASE("linear spring-dashpot: the restitution's error falls with the step", "[dem][two-body][linear]") {
  const ClosedForm cf = closed_form(0.5);
  const double coarse = std::abs(impact(0.5, 0.5, cf.duration / 500).restitution - cf.restitution);
  const double fine = std::abs(impact(0.5, 0.5, cf.duration / 4000).restitution - cf.restitution);
  INFO("error at t_c/500: " << coarse << ", at t_c/4000: " << fine);
  CHECK(fine < coarse / 4);
}

TEST_CASE("linear spring-dashpot: resolved per pair, other pairs keep Hertz", "[dem][terms][linear]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a"), b = fixtures::add_mat(s, "b");
  InteractionParams lin = fixtures::frictionless(0.5);
  lin.normal_model = NormalModel::LinearSpringDashpot;
  lin.normal_stiffness = kK;
  s.materials.set_interaction(a, a, lin);
  s.materials.set_interaction(a, b, fixtures::frictionless(0.5));
  CHECK(s.materials.law(a, a).linear);
  CHECK(s.materials.law(a, a).lsd_k == kK);
  CHECK_FALSE(s.materials.law(a, b).linear);
  CHECK(terms::active_terms(s.materials.law(a, a)) ==
        std::vector<std::string>{"normal:linear_spring_dashpot", "damping:tsuji", "tangential:mindlin"});
  CHECK(terms::active_terms(s.materials.law(a, b)).front() == "normal:hertz");
  // a linear pair without a stiffness, or with JKR cohesion, is refused
  lin.normal_stiffness = 0;
  CHECK_THROWS_WITH(s.materials.set_interaction(b, b, lin), Catch::Contains("normal_stiffness"));
  lin.normal_stiffness = kK;
  lin.surface_energy = 0.1;
  CHECK_THROWS_WITH(s.materials.set_interaction(b, b, lin),
                    Catch::Contains("normal:linear_spring_dashpot cannot be combined with cohesion:jkr"));
}
