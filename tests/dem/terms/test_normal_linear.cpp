// The linear spring-dashpot normal law (dem/terms/normal_linear.hpp), the worked example of
// docs/adding_a_term.md: a head-on impact of two spheres in the Simulation against the damped
// oscillator's closed form, t_c = pi / omega_d and e = exp(-c pi / (2 m* omega_d)); its selection,
// resolution, refusals and time-step limit, and its keys in the one interaction reader.
#include <catch2/catch.hpp>

#include <cmath>
#include <iomanip>
#include <numbers>

#include "case_io/interaction_reader.hpp"
#include "dem/terms/normal_linear.hpp"
#include "dem/terms/registry.hpp"
#include "dem/timestep.hpp"
#include "../fixtures.hpp"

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
  terms::select_model(p, "normal", "linear_spring_dashpot");
  terms::stored_set<"normal_stiffness">(p, kK);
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
  terms::select_model(lin, "normal", "linear_spring_dashpot");
  CHECK(terms::normal_plugin(lin.normal_model) == terms::find_term("normal", "linear_spring_dashpot"));
  CHECK(terms::is_active(*terms::find_term("normal", "linear_spring_dashpot"), lin));
  CHECK_FALSE(terms::is_active(*terms::find_term("normal", "hertz"), lin));
  terms::stored_set<"normal_stiffness">(lin, kK);
  s.materials.set_interaction(a, a, lin);
  s.materials.set_interaction(a, b, fixtures::frictionless(0.5));
  const ContactLaw& L = s.materials.law(a, a);
  REQUIRE(L.normal_plugin == terms::find_term("normal", "linear_spring_dashpot"));
  CHECK(L.plugin_law[0] == kK);
  CHECK(L.plugin_law[1] == terms::NormalLinearSpringDashpot::damping_ratio(0.5));
  CHECK(s.materials.law(a, b).normal_plugin == nullptr);
  CHECK(terms::active_terms(L) ==
        std::vector<std::string>{"normal:linear_spring_dashpot", "damping:tsuji", "tangential:mindlin"});
  CHECK(terms::active_terms(s.materials.law(a, b)).front() == "normal:hertz");
  // a linear pair without a stiffness, or with JKR cohesion, is refused
  InteractionParams none = lin;
  none.values = {};
  CHECK_THROWS_WITH(s.materials.set_interaction(b, b, none),
                    Catch::Contains("normal_stiffness must be a number > 0 N/m with normal_model linear_spring_dashpot"));
  lin.surface_energy = 0.1;
  CHECK_THROWS_WITH(s.materials.set_interaction(b, b, lin),
                    Catch::Contains("normal:linear_spring_dashpot cannot be combined with cohesion:jkr"));
  CHECK_THROWS_WITH(terms::select_model(lin, "normal", "linear"),
                    Catch::Contains("expected \"hertz\" or \"linear_spring_dashpot\""));
}

TEST_CASE("linear spring-dashpot: its stable step 2 sqrt(m*/k_n) enters the time-step report", "[dem][terms][linear]") {
  Simulation s;
  InteractionParams p = fixtures::frictionless(0.5);
  terms::select_model(p, "normal", "linear_spring_dashpot");
  terms::stored_set<"normal_stiffness">(p, kK);
  fixtures::two_spheres(s, kR, 1e-3 * kR, 0.1, p, {1e7, 0.3, kRho});
  const TimeStepReport rep = s.time_step_report_at(1e-7);
  const double ms = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR / 2;
  bool found = false;
  for (const auto& l : rep.limits)
    if (l.what.rfind("linear ", 0) == 0) {
      found = true;
      CHECK_THAT(l.step, Catch::Matchers::WithinRel(2 * std::sqrt(ms / kK), 1e-12));
    }
  CHECK(found);
}

namespace {
// Reads the text's table as one interaction; "" or the refusal's message.
std::string read(const std::string& text, InteractionParams& p, const trench::cases::InteractionReading& how = {}) {
  try {
    const toml::table t = toml::parse(std::string_view(text), std::string_view("pair.toml"));
    trench::cases::TableReader r(t, "pair.toml", "interactions.0");
    trench::cases::read_interaction(r, p, how, "'a'-'b'");
    r.finish();
  } catch (const trench::cases::CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("linear spring-dashpot: the one interaction reader takes its keys from the declaration", "[dem][terms][linear][case_io]") {
  using How = trench::cases::InteractionReading;
  const std::string entry = "restitution = 0.4\nnormal_model = \"linear_spring_dashpot\"\nnormal_stiffness = 2e4\n";
  InteractionParams p;
  REQUIRE(read(entry, p).empty());
  CHECK(terms::normal_plugin(p.normal_model) == terms::find_term("normal", "linear_spring_dashpot"));
  CHECK(terms::stored_get<"normal_stiffness">(p) == 2e4);
  // refused with the file, line and column: no stiffness, a bad one, an unknown model, JKR cohesion
  InteractionParams q;
  CHECK_THAT(read("restitution = 0.4\nnormal_model = \"linear_spring_dashpot\"\n", q),
             Catch::Contains("[interactions.0] key 'normal_stiffness': expected a number (missing)"));
  CHECK_THAT(read("restitution = 0.4\nnormal_model = \"linear_spring_dashpot\"\nnormal_stiffness = -1.0\n", q),
             Catch::Contains("pair.toml:3:20:") && Catch::Contains("'normal_stiffness': expected a number > 0 (got -1"));
  CHECK_THAT(read("restitution = 0.4\nnormal_model = \"linear\"\n", q),
             Catch::Contains("pair.toml:2:16:") &&
                 Catch::Contains("'normal_model': expected \"hertz\" or \"linear_spring_dashpot\""));
  // a soil-bin layer's overrides, and its soil-steel pair under the steel_ prefix
  const How layer{How::Mode::Overrides, "", true}, steel{How::Mode::Overrides, "steel_", false};
  InteractionParams r;
  REQUIRE(read("normal_model = \"linear_spring_dashpot\"\nnormal_stiffness = 5e3\n", r, layer).empty());
  CHECK(terms::stored_get<"normal_stiffness">(r) == 5e3);
  InteractionParams u;
  CHECK_THAT(read("normal_model = \"linear_spring_dashpot\"\n", u, layer),
             Catch::Contains("'normal_stiffness': expected a number > 0 (missing)"));
  CHECK_THAT(read("steel_normal_model = \"linear_spring_dashpot\"\nsteel_normal_stiffness = 0\n", u, steel),
             Catch::Contains("'steel_normal_stiffness': expected a number > 0 (got 0"));
}
