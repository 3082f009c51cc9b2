// Candidate effects (diagnosis/effects.hpp): the registry, parameters, bounds and the command-line
// form, and each effect's apply step on a tiny hand-built soil bin (a 10 x 10 x 6 lattice of
// touching 10 mm particles in the paper's three layers, thinned to 20 mm each), checking that it
// changes exactly what it says and nothing else. Also the synthetic recording's noise.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <string>

#include "coupling/speed_profile.hpp"
#include "dem/bonds.hpp"
#include "dem/soil_bin.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"
#include "diagnosis/effects_synth.hpp"

using namespace diagnosis;
using Catch::Contains;

namespace {

// A tiny bin: layers surface [0, 0.02), middle [0.02, 0.04), deep [0.04, 0.06] m; particle
// centres at depths 0.005, 0.015, ..., 0.055 m and x = 0.005, 0.015, ..., 0.095 m.
struct Tiny {
  dem::SoilBinSpec spec = dem::SoilBinSpec::paper_defaults();
  dem::Simulation sim;
  std::unique_ptr<dem::BondModel> bonds;
  coupling::TrenchRunParams run;
  dem::SoilBinSetup su;
  std::unique_ptr<TrenchSetup> setup;
  static constexpr double r = 0.005;

  explicit Tiny(bool with_bonds) {
    spec.length = 0.1;
    spec.width = 0.1;
    spec.depth = 0.06;
    spec.coarse_grain_diameter = 0.01;
    const double tops[] = {0.0, 0.02, 0.04};
    for (int k = 0; k < 3; ++k) {
      spec.layers[k].top = tops[k];
      spec.layers[k].bottom = tops[k] + 0.02;
    }
    spec.gravity = dem::Vec3::Zero();
    su = dem::setup_soil_bin(spec, sim);
    dem::Id id = 0;
    for (int iz = 0; iz < 6; ++iz)
      for (int iy = 0; iy < 10; ++iy)
        for (int ix = 0; ix < 10; ++ix) {
          const dem::Vec3 x(0.005 + 0.01 * ix, -0.045 + 0.01 * iy, -0.005 - 0.01 * iz);
          const int L = spec.layer_of_depth(-x.z());
          sim.particles.add(id++, r, spec.layers[L].soil.density, su.layer_material[L], x, dem::Vec3::Zero(),
                            dem::Vec3::Zero(), L);
        }
    if (with_bonds) bonds = std::make_unique<dem::BondModel>(sim, 7);
    sim.initialize();
    if (bonds) REQUIRE(bonds->form_bonds() > 0);
    setup.reset(new TrenchSetup{sim, bonds.get(), spec, run, su.steel, su.steel});
  }
  std::vector<AppliedEffect> apply(const std::string& text) { return apply_effects({parse_effect(text)}, *setup); }
  const dem::ContactLaw& law(std::size_t i, std::size_t j) const {
    return sim.materials.law(sim.particles.material[i], sim.particles.material[j]);
  }
  double depth(std::size_t i) const { return -sim.particles.x[i].z(); }
  // The particle at lattice position (ix, iy, iz), found by its id (the store may be re-sorted).
  std::size_t at(int ix, int iy, int iz) const {
    const dem::Id id = iz * 100 + iy * 10 + ix;
    const auto& ids = sim.particles.id;
    const auto it = std::find(ids.begin(), ids.end(), id);
    REQUIRE(it != ids.end());
    return static_cast<std::size_t>(it - ids.begin());
  }
  std::size_t n() const { return sim.particles.size(); }
};

double report(const AppliedEffect& a, const std::string& key) {
  for (const auto& [k, v] : a.report.numbers)
    if (k == key) return v;
  FAIL("no report number " << key);
  return 0;
}


}  // namespace

TEST_CASE("effects_registry_lists_the_seven_effects", "[diagnosis][effects]") {
  std::set<std::string> names;
  for (const auto& d : effect_registry()) {
    INFO(d.name);
    names.insert(d.name);
    CHECK_FALSE(d.description.empty());
    CHECK_FALSE(d.changes.empty());
    CHECK(static_cast<bool>(d.apply));
    CHECK_FALSE(d.params.empty());
    for (const auto& p : d.params) {
      INFO(p.name);
      CHECK_FALSE(p.unit.empty());
      CHECK_FALSE(p.what.empty());
      CHECK(p.lo <= p.def);
      CHECK(p.def <= p.hi);
      CHECK(check_param_value(p, p.def).empty());
      CHECK_FALSE(check_param_value(p, p.hi + 1).empty());
      CHECK_FALSE(check_param_value(p, p.lo - 1).empty());
      CHECK_FALSE(check_param_value(p, NAN).empty());
    }
    // the defaults pass the cross-parameter check
    CHECK_NOTHROW(make_effect(d.name, {}));
    CHECK(find_effect(d.name) == &d);
  }
  CHECK(names == std::set<std::string>{"stratification", "bond_spread", "hard_pan", "patch", "rolling_resistance",
                                       "adhesion", "recorded_speed"});
  CHECK(effect_registry().size() == 7);
  CHECK(find_effect("wet_spot") == nullptr);
}

TEST_CASE("effects_parse_command_line_form", "[diagnosis][effects]") {
  const Effect e = parse_effect("hard_pan:top=0.05,bottom=0.1, strength_factor = 4");
  CHECK(e.name() == "hard_pan");
  CHECK(e["top"] == 0.05);
  CHECK(e["bottom"] == 0.1);
  CHECK(e["strength_factor"] == 4);
  CHECK(e["friction_factor"] == find_param(*e.def, "friction_factor")->def);   // default filled
  // text() reads back to the same effect, every parameter exactly
  const Effect back = parse_effect(e.text());
  CHECK(back.values == e.values);
  CHECK(e.text().rfind("hard_pan:top=0.05,bottom=0.1,strength_factor=4,", 0) == 0);
  // a name alone: the defaults
  const Effect d = parse_effect("adhesion");
  CHECK(d["surface_energy"] == find_param(*d.def, "surface_energy")->def);
  CHECK(parse_effect("bond_spread:seed=12").values.at("seed") == 12);
  for (const std::string t : {"patch:x0=1e-1,x1=0.3", "recorded_speed:speed_factor=0.9", "rolling_resistance:factor=0",
                              "stratification:contrast=3"})
    CHECK_NOTHROW(parse_effect(t));
}

TEST_CASE("effects_parse_rejects_bad_input", "[diagnosis][effects]") {
  auto refuse = [](const std::string& t, const std::string& what) {
    INFO(t);
    try {
      parse_effect(t);
      FAIL("accepted " << t);
    } catch (const EffectError& e) {
      CHECK_THAT(e.what(), Contains("--effect '" + t + "'"));
      CHECK_THAT(e.what(), Contains(what));
    }
  };
  refuse("wet_spot:x0=1", "unknown effect 'wet_spot' (expected one of: stratification, bond_spread, hard_pan");
  refuse("", "expected NAME or NAME:param=value");
  refuse("hard_pan:tpo=0.1", "unknown parameter 'tpo' of effect 'hard_pan' (expected one of: top, bottom,");
  refuse("hard_pan:strength_factor=50", "parameter 'strength_factor': expected a value in [1, 20] (factor on JKR");
  refuse("hard_pan:strength_factor=0.5", "expected a value in [1, 20]");
  refuse("hard_pan:top=abc", "parameter 'top': expected a number (got 'abc')");
  refuse("hard_pan:top=0.1x", "expected a number (got '0.1x')");
  refuse("hard_pan:top=", "expected a number (got '')");
  refuse("hard_pan:top=nan", "expected a value in [0, 2] m");
  refuse("hard_pan:top", "expected param=value");
  refuse("hard_pan:top=0.1,", "expected param=value");
  refuse("hard_pan:top=0.1,top=0.2", "parameter 'top' given twice");
  refuse("hard_pan:top=0.2,bottom=0.1", "parameter 'bottom': expected a depth greater than top");
  refuse("patch:x0=0.5,x1=0.4", "parameter 'x1': expected a position greater than x0");
  refuse("bond_spread:seed=1.5", "parameter 'seed': expected a whole number in [0, 2147483647]");
  refuse("bond_spread:spread=0.95", "expected a value in [0, 0.9]");
  refuse("adhesion:surface_energy=-1", "expected a value in [0, 30] J/m^2");
  refuse("recorded_speed:speed_factor=3", "expected a value in [0.5, 1.5]");
  // make_effect (the case reader's path) checks the same
  CHECK_THROWS_WITH(make_effect("hard_pan", {{"top", 3}}), Contains("parameter 'top': expected a value in [0, 2] m"));
  CHECK_THROWS_WITH(make_effect("hard_pan", {{"nope", 3}}), Contains("unknown parameter 'nope'"));
  CHECK_THROWS_WITH(make_effect("nope", {}), Contains("unknown effect 'nope'"));
}

TEST_CASE("effect_hard_pan_scales_the_band_only_without_bonds", "[diagnosis][effects]") {
  Tiny t(false);
  const Tiny base(false);
  const auto a = t.apply("hard_pan:top=0.01,bottom=0.03,strength_factor=4,friction_factor=1.5");
  CHECK(report(a[0], "particles") == 200);   // depths 0.015 and 0.025: 2 lattice planes of 100
  CHECK(report(a[0], "materials_added") == 2);   // surface and middle layer particles in the band
  CHECK_FALSE(a[0].report.notes.empty());     // stiffness has nothing to act on without bonds
  for (std::size_t i = 0; i < t.n(); ++i) {
    const bool in = t.depth(i) >= 0.01 && t.depth(i) < 0.03;
    INFO("particle " << i << " depth " << t.depth(i));
    const dem::ContactLaw& L = t.law(i, i);
    const dem::ContactLaw& B = base.law(i, i);
    if (in) {
      CHECK(t.sim.particles.material[i] != base.sim.particles.material[i]);
      CHECK(L.gamma == Approx(4 * B.gamma));
      CHECK(L.mu_s == Approx(1.5 * B.mu_s));
      CHECK(L.mu_r == B.mu_r);
    } else {
      CHECK(t.sim.particles.material[i] == base.sim.particles.material[i]);
      CHECK(L.gamma == B.gamma);
      CHECK(L.mu_s == B.mu_s);
    }
    // the wall (and tool) rows are copied unchanged
    const dem::ContactLaw& W = t.sim.materials.law(t.sim.particles.material[i], t.su.steel);
    const dem::ContactLaw& WB = base.sim.materials.law(base.sim.particles.material[i], base.su.steel);
    CHECK(W.gamma == WB.gamma);
    CHECK(W.mu_s == WB.mu_s);
  }
  // across the band's top edge (depth 0.005 above 0.015): the mixing rule
  const std::size_t above = t.at(3, 3, 0), inside = t.at(3, 3, 1);
  CHECK(t.law(above, inside).gamma == Approx(std::sqrt(4.0) * base.law(above, inside).gamma));
  CHECK(t.law(above, inside).mu_s == Approx(0.5 * (1 + 1.5) * base.law(above, inside).mu_s));
  // a complete table: the simulation steps
  CHECK_NOTHROW(t.sim.step());
  // a band without particles is an error, not a silent no-op
  Tiny e(false);
  CHECK_THROWS_WITH(e.apply("hard_pan:top=1.0,bottom=1.5"), Contains("no particle centre lies at a depth in [top, bottom)"));
}

TEST_CASE("effect_hard_pan_scales_bonds_inside_the_band", "[diagnosis][effects][bonds]") {
  Tiny t(true);
  const std::vector<dem::Bond> before = t.bonds->bonds();
  const auto a = t.apply("hard_pan:top=0.01,bottom=0.03,strength_factor=3,stiffness_factor=2");
  CHECK(report(a[0], "bonds_scaled") > 0);
  const auto& after = t.bonds->bonds();
  REQUIRE(after.size() == before.size());
  std::size_t in_in = 0, cross = 0, out = 0;
  for (std::size_t k = 0; k < after.size(); ++k) {
    const auto& b0 = before[k];
    const auto& b1 = after[k];
    REQUIRE(b0.a == b1.a);
    auto inside = [&](dem::Index i) { return t.depth(i) >= 0.01 && t.depth(i) < 0.03; };
    const bool ia = inside(b1.ia), ib = inside(b1.ib);
    if (ia && ib) {
      ++in_in;
      CHECK(b1.coeffs.sigma_max == Approx(3 * b0.coeffs.sigma_max));
      CHECK(b1.coeffs.tau_max == Approx(3 * b0.coeffs.tau_max));
      CHECK(b1.coeffs.Sn == Approx(2 * b0.coeffs.Sn));
      CHECK(b1.coeffs.St == Approx(2 * b0.coeffs.St));
    } else if (ia || ib) {
      ++cross;
      CHECK(b1.coeffs.sigma_max == b0.coeffs.sigma_max);   // the weaker side's strength
      CHECK(b1.coeffs.Sn == Approx(std::sqrt(2.0) * b0.coeffs.Sn));
    } else {
      ++out;
      CHECK(b1.coeffs.sigma_max == b0.coeffs.sigma_max);
      CHECK(b1.coeffs.Sn == b0.coeffs.Sn);
    }
    CHECK(b1.coeffs.Rb == b0.coeffs.Rb);
  }
  CHECK(in_in > 0);
  CHECK(cross > 0);
  CHECK(out > 0);
  // the table entry of the band's material carries the factors for bonds formed later
  const std::size_t i = t.at(2, 2, 1);
  const dem::BondParams& bp = t.law(i, i).bond;
  CHECK(bp.normal_strength == Approx(3 * t.spec.layers[0].soil_soil.bond.normal_strength));
  CHECK_NOTHROW(t.sim.step());
}

TEST_CASE("effect_patch_scales_an_x_range", "[diagnosis][effects]") {
  Tiny t(false);
  const Tiny base(false);
  const auto a = t.apply("patch:x0=0.03,x1=0.06,strength_factor=0.5,friction_factor=0.8,depth=0.02");
  CHECK(report(a[0], "particles") == 3 * 10 * 2);   // x = 0.035, 0.045, 0.055; depths 0.005, 0.015
  for (std::size_t i = 0; i < t.n(); ++i) {
    const double x = t.sim.particles.x[i].x();
    const bool in = x >= 0.03 && x < 0.06 && t.depth(i) < 0.02;
    INFO("particle " << i);
    CHECK((t.sim.particles.material[i] != base.sim.particles.material[i]) == in);
    CHECK(t.law(i, i).gamma == Approx((in ? 0.5 : 1.0) * base.law(i, i).gamma));
    CHECK(t.law(i, i).mu_s == Approx((in ? 0.8 : 1.0) * base.law(i, i).mu_s));
  }
  CHECK_NOTHROW(t.sim.step());
}

TEST_CASE("effect_adhesion_sets_soil_tool_surface_energy_only", "[diagnosis][effects]") {
  Tiny t(false);
  const int n_before = t.sim.materials.size();
  const auto a = t.apply("adhesion:surface_energy=3.5");
  REQUIRE(t.setup->tool_material != t.su.steel);
  CHECK(t.sim.materials.size() == n_before + 1);
  CHECK(t.sim.materials.material(t.setup->tool_material).name == "steel_tool");
  CHECK(report(a[0], "soil_tool_rows") == 3);
  for (int L : t.su.layer_material) {
    CHECK(t.sim.materials.law(L, t.setup->tool_material).gamma == 3.5);
    CHECK(t.sim.materials.law(L, t.setup->tool_material).mu_s == t.sim.materials.law(L, t.su.steel).mu_s);
    CHECK(t.sim.materials.law(L, t.su.steel).gamma == 0);   // the walls keep the paper's no adhesion
  }
  for (const auto& w : t.sim.walls) CHECK(w.material == t.su.steel);
  // a second adhesion effect reuses the tool's material
  apply_effects({parse_effect("adhesion:surface_energy=1")}, *t.setup);
  CHECK(t.sim.materials.size() == n_before + 1);
  CHECK(t.sim.materials.law(t.su.layer_material[0], t.setup->tool_material).gamma == 1);
}

TEST_CASE("effect_recorded_speed_changes_the_track_speed", "[diagnosis][effects]") {
  Tiny t(false);
  const double V = t.run.field_speed;
  const auto a = t.apply("recorded_speed:speed_factor=0.9");
  CHECK(t.run.field_speed == Approx(0.9 * V));
  CHECK(report(a[0], "nominal_speed_m_s") == V);
  // the profile the run builds from these parameters holds 0.9 V over the same distances
  const coupling::SpeedProfile p({t.run.field_speed, t.run.accel_distance, t.run.hold_distance, t.run.decel_distance, 0});
  const double tm = 0.5 * (p.accel_end() + p.hold_end());
  CHECK(p.velocity(tm) == Approx(0.9 * V));
  CHECK(p.position(p.end_time() + 1) == Approx(t.run.accel_distance + t.run.hold_distance + t.run.decel_distance));
  CHECK(p.hold_end() - p.accel_end() == Approx(t.run.hold_distance / (0.9 * V)));
}

TEST_CASE("effect_rolling_resistance_scales_every_soil_entry", "[diagnosis][effects]") {
  Tiny t(false);
  const Tiny base(false);
  t.apply("rolling_resistance:factor=2");
  const auto& T = t.sim.materials;
  for (int a = 0; a < T.size(); ++a)
    for (int b = 0; b < T.size(); ++b) {
      if (!T.has_interaction(a, b)) continue;
      const bool soil = a != t.su.steel || b != t.su.steel;
      CHECK(T.law(a, b).mu_r == Approx((soil ? 2.0 : 1.0) * base.sim.materials.law(a, b).mu_r));
      CHECK(T.law(a, b).gamma == base.sim.materials.law(a, b).gamma);
    }
}

TEST_CASE("effect_stratification_blends_the_layers", "[diagnosis][effects]") {
  const auto& L = dem::SoilBinSpec::paper_defaults().layers;
  const double mean = (L[0].soil_soil.surface_energy + L[1].soil_soil.surface_energy + L[2].soil_soil.surface_energy) / 3;
  const double mean_st = (L[0].soil_steel.static_friction + L[1].soil_steel.static_friction + L[2].soil_steel.static_friction) / 3;
  {
    Tiny t(false);
    t.apply("stratification:contrast=0");   // homogeneous
    for (int k = 0; k < 3; ++k) {
      const int m = t.su.layer_material[k];
      CHECK(t.sim.materials.law(m, m).gamma == Approx(mean));
      CHECK(t.sim.materials.law(m, t.su.steel).mu_s == Approx(mean_st));
    }
    CHECK(t.sim.materials.law(t.su.layer_material[0], t.su.layer_material[2]).gamma == Approx(mean));
  }
  {
    Tiny t(false);
    const Tiny base(false);
    t.apply("stratification:contrast=1");   // the case's layers
    for (int a = 0; a < t.sim.materials.size(); ++a)
      for (int b = 0; b < t.sim.materials.size(); ++b)
        CHECK(t.sim.materials.law(a, b).gamma == Approx(base.sim.materials.law(a, b).gamma));
  }
  {
    Tiny t(true);
    const std::vector<dem::Bond> before = t.bonds->bonds();
    t.apply("stratification:contrast=2");
    const int m0 = t.su.layer_material[0];
    CHECK(t.sim.materials.law(m0, m0).gamma == Approx(mean + 2 * (L[0].soil_soil.surface_energy - mean)));
    // bonds within the surface layer: strengths x (new table value / old)
    const double s_old = L[0].soil_soil.bond.normal_strength;
    const double s_mean = (L[0].soil_soil.bond.normal_strength + L[1].soil_soil.bond.normal_strength +
                           L[2].soil_soil.bond.normal_strength) / 3;
    const double s_new = std::max(0.01 * s_mean, s_mean + 2 * (s_old - s_mean));
    std::size_t checked = 0;
    for (std::size_t k = 0; k < before.size(); ++k) {
      const auto& b = t.bonds->bonds()[k];
      if (t.sim.particles.material[b.ia] != m0 || t.sim.particles.material[b.ib] != m0) continue;
      CHECK(b.coeffs.sigma_max == Approx(before[k].coeffs.sigma_max * s_new / s_old));
      ++checked;
    }
    CHECK(checked > 0);
    CHECK_NOTHROW(t.sim.step());
  }
}

TEST_CASE("effect_bond_spread_redraws_strengths", "[diagnosis][effects][bonds]") {
  Tiny t(true), u(true);
  t.apply("bond_spread:spread=0.4,seed=5");
  u.apply("bond_spread:spread=0.4,seed=5");
  const auto& T = t.sim.materials;
  std::set<double> factors;
  for (std::size_t k = 0; k < t.bonds->bonds().size(); ++k) {
    const auto& b = t.bonds->bonds()[k];
    const double base = T.law(t.sim.particles.material[b.ia], t.sim.particles.material[b.ib]).bond.normal_strength;
    const double f = b.coeffs.sigma_max / base;
    CHECK(f >= 0.6 - 1e-12);
    CHECK(f < 1.4);
    factors.insert(f);
    CHECK(b.coeffs.sigma_max == u.bonds->bonds()[k].coeffs.sigma_max);   // deterministic
  }
  CHECK(factors.size() > t.bonds->bonds().size() / 2);   // drawn per bond
  Tiny w(true);
  w.apply("bond_spread:spread=0.4,seed=6");
  CHECK(w.bonds->bonds()[0].coeffs.sigma_max != t.bonds->bonds()[0].coeffs.sigma_max);
}

TEST_CASE("effect_bond_spread_without_bonds_spreads_surface_energy", "[diagnosis][effects]") {
  Tiny t(false);
  const Tiny base(false);
  const auto a = t.apply("bond_spread:spread=0.8,seed=2");
  CHECK(report(a[0], "particles") == 600);
  CHECK(report(a[0], "materials_added") > 8);   // 8 classes in each of 3 layers, most present
  std::set<double> f;
  for (std::size_t i = 0; i < t.n(); ++i) {
    const double k = t.law(i, i).gamma / base.law(i, i).gamma;
    f.insert(std::round(k * 1e9) / 1e9);
    CHECK(k >= 0.2 - 1e-12);
    CHECK(k <= 1.8 + 1e-12);
  }
  CHECK(f.size() == 8);
  CHECK_NOTHROW(t.sim.step());
}

TEST_CASE("effects_apply_in_their_order_and_deterministically", "[diagnosis][effects]") {
  Tiny t(false), u(false);
  const std::vector<Effect> list = {parse_effect("adhesion:surface_energy=2"), parse_effect("hard_pan:top=0,bottom=0.02"),
                                    parse_effect("stratification:contrast=0.5")};
  const auto a = apply_effects(list, *t.setup);
  REQUIRE(a.size() == 3);
  CHECK(a[0].effect.name() == "stratification");
  CHECK(a[1].effect.name() == "hard_pan");
  CHECK(a[2].effect.name() == "adhesion");
  apply_effects(list, *u.setup);
  REQUIRE(t.sim.materials.size() == u.sim.materials.size());
  for (int m = 0; m < t.sim.materials.size(); ++m) CHECK(t.sim.materials.material(m).name == u.sim.materials.material(m).name);
  for (int x = 0; x < t.sim.materials.size(); ++x)
    for (int y = 0; y < t.sim.materials.size(); ++y) {
      REQUIRE(t.sim.materials.has_interaction(x, y) == u.sim.materials.has_interaction(x, y));
      if (t.sim.materials.has_interaction(x, y)) CHECK(t.sim.materials.law(x, y).gamma == u.sim.materials.law(x, y).gamma);
    }
  CHECK(t.sim.particles.material == u.sim.particles.material);
  // the region materials copy the blended layer: hard pan after stratification
  const int m = t.sim.particles.material[t.at(0, 0, 0)];
  CHECK(t.sim.materials.material(m).name == "soil_surface/hard_pan");
  CHECK_NOTHROW(t.sim.step());
}

TEST_CASE("synthetic_noise_is_reproducible_gaussian", "[diagnosis][synthesize]") {
  NormalSource a(42), b(42);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = a.next();
    CHECK(z == b.next());
    s += z;
    s2 += z * z;
  }
  CHECK(std::abs(s / n) < 0.01);
  CHECK(std::sqrt(s2 / n) == Approx(1).epsilon(0.01));
  // the first deviates of seed 1 (fixed: the same on every platform)
  NormalSource c(1);
  const double z0 = c.next(), z1 = c.next();
  std::mt19937_64 g(1);
  const double u1 = 1 - effects::uniform53(g()), u2 = effects::uniform53(g());
  CHECK(z0 == Approx(std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2)).epsilon(1e-15));
  CHECK(z1 == Approx(std::sqrt(-2 * std::log(u1)) * std::sin(2 * std::numbers::pi * u2)).epsilon(1e-15));

  Recording r;
  r.force.x = {0, 1, 2};
  r.force.t = {0, 1, 2};
  r.force.fx = {10, 10, 10};
  r.force.fz = {5, 5, 5};
  r.profiles.push_back({0.5, {0, 0.1}, {0, 0}});
  Recording q = r;
  add_measurement_noise(r, 2.0, 0.001, 9);
  NormalSource h(9);
  for (int i = 0; i < 3; ++i) {
    CHECK(r.force.fx[i] == 10 + 2.0 * h.next());
    CHECK(r.force.fz[i] == 5 + 2.0 * h.next());
  }
  CHECK(r.profiles[0].z[0] == 0.001 * h.next());
  CHECK(*r.conditions.noise_force == 2.0);
  CHECK(*r.conditions.noise_profile == 0.001);
  add_measurement_noise(q, 0.0, 0.001, 9);   // no force noise: the same profile noise
  CHECK(q.force.fx == std::vector<double>{10, 10, 10});
  CHECK(q.profiles[0].z == r.profiles[0].z);
  CHECK_FALSE(q.conditions.noise_force.has_value());
  CHECK(fnv1a_hex("") == "cbf29ce484222325");
}
