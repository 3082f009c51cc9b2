// The stratified soil bin (dem/soil_bin.hpp): generation, layers, quiet bed, bonds, state files.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>

#include "dem/checkpoint.hpp"
#include "dem/soil_bin.hpp"
#include "tests/dem/fixtures.hpp"

#include "dem/bonds.hpp"

namespace fs = std::filesystem;

// Packing the tiny bin (4 mm particles in a 40 x 30 x 30 mm box, wall bands a large part of each
// layer) reaches with the default settling laws; measured values in the test's INFO.
#define TINY_MIN_SOLID_FRACTION 0.50
#define TINY_MIN_INTERIOR 0.55

namespace {

// A tiny bin: 40 x 30 x 30 mm, 4 mm particles, three 10 mm layers (a few hundred particles).
dem::SoilBinSpec tiny_spec(std::uint64_t seed = 7) {
  dem::SoilBinSpec s = dem::SoilBinSpec::paper_defaults();
  s.length = 0.04;
  s.width = 0.03;
  s.depth = 0.03;
  s.layers[0].top = 0.0;
  s.layers[0].bottom = 0.01;
  s.layers[1].top = 0.01;
  s.layers[1].bottom = 0.02;
  s.layers[2].top = 0.02;
  s.layers[2].bottom = 0.03;
  s.diameter_mean = 4e-3;
  s.diameter_std = 0.4e-3;
  s.overfill_height = 0.01;
  s.resettle_time = 0.005;
  s.relax_time = 0.005;
  s.settle_speed = 0.01;   // quick: KE per particle below 1/2 m (1 cm/s)^2
  s.seed = seed;
  return s;
}

struct Built {
  std::unique_ptr<dem::Simulation> sim = std::make_unique<dem::Simulation>();
  std::unique_ptr<dem::BondModel> bonds;
  dem::SoilBinReport rep;
  dem::BondModel* bond_ptr() {
    return bonds.get();
  }
};

Built build(const dem::SoilBinSpec& spec) {
  Built b;
  b.bonds = std::make_unique<dem::BondModel>(*b.sim, spec.seed);
  dem::SoilBinSpec s = spec;
  b.rep = dem::build_soil_bin(s, *b.sim, b.bond_ptr());
  return b;
}

// One build shared by the tests that only read it.
Built& shared_bin() {
  static Built b = build(tiny_spec());
  return b;
}

}  // namespace

TEST_CASE("soil bin: paper defaults are Table 7, the Table 1 centre and Section 2.1", "[soil_bin]") {
  const dem::SoilBinSpec s = dem::SoilBinSpec::paper_defaults();
  REQUIRE(s.layers.size() == 3);
  CHECK(s.layers[0].soil.name == "soil_surface");
  CHECK(s.layers[2].bottom == Approx(0.21));
  CHECK(s.layers[1].soil_soil.rolling_friction == Approx(0.198));
  CHECK(s.layers[2].soil_steel.static_friction == Approx(0.366));
  CHECK(s.layers[0].soil_soil.surface_energy == Approx(9.981));
  CHECK(s.layers[1].soil_soil.bond.normal_stiffness == Approx(5.76e8));
  CHECK(s.layers[2].soil_soil.bond.shear_stiffness == Approx(2.403e8));
  CHECK(s.layers[0].soil_soil.bond.normal_strength == Approx(4.893e7));
  CHECK(s.layers[2].soil_soil.bond.shear_strength == Approx(6.601e7));
  CHECK(s.layers[1].moisture == Approx(12.19));
  CHECK(s.layers[0].soil.density == 1810);
  CHECK(s.layers[0].soil_soil.restitution == 0.5);
  CHECK(s.layers[0].soil_soil.static_friction == 0.6);
  CHECK(s.layers[0].soil_steel.restitution == 0.35);
  CHECK(s.layers[0].soil_steel.rolling_friction == 0.3);
  CHECK(s.steel.density == 7850);
  CHECK_NOTHROW(s.validate());
}

TEST_CASE("soil bin: cross-layer mixing rule", "[soil_bin]") {
  const dem::SoilBinSpec s = dem::SoilBinSpec::paper_defaults();
  const auto& a = s.layers[0].soil_soil;
  const auto& b = s.layers[1].soil_soil;
  const dem::InteractionParams m = dem::mix_interactions(a, b);
  CHECK(m.rolling_friction == Approx(0.5 * (0.2 + 0.198)));
  CHECK(m.surface_energy == Approx(std::sqrt(9.981 * 7.078)));
  CHECK(m.bond.normal_stiffness == Approx(std::sqrt(1.703e8 * 5.76e8)));
  CHECK(m.bond.normal_strength == Approx(4.373e7));   // the weaker of the two
  CHECK(m.bond.shear_strength == Approx(1.484e7));
  // and it is what the material table holds for the surface-middle pair
  dem::Simulation sim;
  const dem::SoilBinSetup su = dem::setup_soil_bin(s, sim);
  const auto& law = sim.materials.law(su.layer_material[0], su.layer_material[1]);
  CHECK(law.gamma == Approx(m.surface_energy));
  CHECK(law.bond.shear_stiffness == Approx(m.bond.shear_stiffness));
  CHECK(sim.walls.size() == 5);
}

TEST_CASE("soil bin: bad specs are refused naming the field", "[soil_bin]") {
  dem::SoilBinSpec s = tiny_spec();
  s.layers[1].top = 0.012;   // gap between surface and middle
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("layers.1") && Catch::Contains("contiguous"));
  s = tiny_spec();
  s.truncation = 20;   // mean - 20 std < 0
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("truncation"));
}

TEST_CASE("soil bin: the tiny bin builds, is level, layered and quiet", "[soil_bin]") {
  Built& b = shared_bin();
  const dem::Simulation& sim = *b.sim;
  const dem::SoilBinReport& r = b.rep;
  const dem::SoilBinSpec spec = tiny_spec();
  INFO("particles " << r.particles << ", trimmed " << r.trimmed << ", steps " << r.settle_steps);
  REQUIRE(r.particles > 200);
  CHECK(r.trimmed > 0);   // the overfill was trimmed: the bed reached above z = 0
  CHECK(r.particles == sim.particles.size());
  // every centre inside the bin, none above the surface
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const auto& x = sim.particles.x[i];
    // trimmed at z = 0; re-settling and relaxation may lift a surface particle by micrometres
    REQUIRE(x.z() <= 0.0 + 1e-2 * spec.mean_diameter());
    REQUIRE(x.z() >= -spec.depth);
    REQUIRE(x.x() >= 0);
    REQUIRE(x.x() <= spec.length);
    REQUIRE(std::abs(x.y()) <= 0.5 * spec.width);
  }
  // quiet: kinetic energy per particle below the threshold
  const double ke = sim.kinetic_energy() / sim.particles.size();
  CHECK(ke < r.settle_threshold);
  CHECK(r.settle_threshold > 0);
  // every particle's layer (and material) is the layer of its depth
  std::size_t mismatch = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const int k = spec.layer_of_depth(-sim.particles.x[i].z());
    if (k != sim.particles.layer[i]) ++mismatch;
    REQUIRE(sim.materials.material(sim.particles.material[i]).name == spec.layers[sim.particles.layer[i]].soil.name);
  }
  INFO("largest excursion " << r.max_layer_mismatch << " m");
  CHECK(mismatch == r.layer_mismatches);
  CHECK(mismatch == 0);
  // every layer populated, densities physical, totals consistent
  std::size_t total = 0;
  for (const auto& L : r.layers) {
    INFO(L.name << ": " << L.particles << " particles, solid fraction " << L.solid_fraction);
    CHECK(L.particles > 30);
    CHECK(L.solid_fraction > 0.25);
    CHECK(L.solid_fraction < 0.74);
    CHECK(L.bulk_density == Approx(L.solid_fraction * 1810));
    total += L.particles;
  }
  CHECK(total == r.particles);
  CHECK(r.mean_coordination > 2.0);
  // the time step follows the rule: 15 % of Rayleigh, within the stable limit
  CHECK(r.dt == Approx(std::min(0.15 * r.rayleigh, 0.9 * 0.3 * r.stable)));
  CHECK(r.dt < 0.3 * r.stable);
}

TEST_CASE("soil bin: settling laws scale cohesion and friction, the full laws come back", "[soil_bin]") {
  dem::SoilBinSpec s = tiny_spec();
  s.settle_surface_energy_factor = 0.0;
  s.settle_friction_factor = 0.5;
  s.settle_rolling_friction_factor = 0.25;
  dem::Simulation sim;
  const dem::SoilBinSetup su = dem::setup_soil_bin(s, sim);
  const int a = su.layer_material[0], b = su.layer_material[1];
  dem::install_soil_interactions(s, su, sim, true);
  CHECK_FALSE(sim.materials.law(a, a).jkr);
  CHECK(sim.materials.law(a, a).gamma == 0.0);
  CHECK(sim.materials.law(a, a).mu_s == Approx(0.5 * 0.6));
  CHECK(sim.materials.law(a, a).mu_r == Approx(0.25 * 0.2));
  CHECK(sim.materials.law(a, b).mu_r == Approx(0.25 * 0.5 * (0.2 + 0.198)));
  CHECK(sim.materials.law(a, su.steel).mu_s == Approx(0.5 * 0.396));
  CHECK(sim.materials.law(a, a).bond.normal_strength == Approx(4.893e7));   // bonds untouched
  dem::install_soil_interactions(s, su, sim, false);
  CHECK(sim.materials.law(a, a).jkr);
  CHECK(sim.materials.law(a, a).gamma == Approx(9.981));
  CHECK(sim.materials.law(a, a).mu_s == Approx(0.6));
  CHECK(sim.materials.law(a, b).gamma == Approx(std::sqrt(9.981 * 7.078)));
  CHECK(sim.materials.law(a, su.steel).mu_s == Approx(0.396));
  s.settle_gravity_factor = 0.5;
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("settle_gravity_factor"));
}

TEST_CASE("soil bin: settled without cohesion, the tiny bin packs densely and ends with the full laws", "[soil_bin]") {
  Built& b = shared_bin();
  const dem::SoilBinReport& r = b.rep;
  const dem::SoilBinSpec spec = tiny_spec();
  REQUIRE(spec.settle_surface_energy_factor == 0.0);   // the default
  for (const auto& L : r.layers) {
    INFO(L.name << ": solid fraction " << L.solid_fraction << ", interior " << L.solid_fraction_interior
                << ", before cohesion " << L.solid_fraction_settled);
    CHECK(L.solid_fraction >= TINY_MIN_SOLID_FRACTION);
    CHECK(L.solid_fraction_settled >= TINY_MIN_SOLID_FRACTION);
    CHECK(L.solid_fraction_interior >= TINY_MIN_INTERIOR);
    CHECK(L.solid_fraction_interior < 0.66);   // a sphere packing, not overlapping spheres
  }
  // after the build every layer has its full parameters: JKR on, the layer's friction
  const dem::Simulation& sim = *b.sim;
  for (std::size_t k = 0; k < spec.layers.size(); ++k) {
    const int m = sim.materials.find(spec.layers[k].soil.name);
    REQUIRE(m >= 0);
    const dem::ContactLaw& law = sim.materials.law(m, m);
    CHECK(law.jkr);
    CHECK(law.gamma == Approx(spec.layers[k].soil_soil.surface_energy));
    CHECK(law.mu_s == Approx(spec.layers[k].soil_soil.static_friction));
    CHECK(law.mu_r == Approx(spec.layers[k].soil_soil.rolling_friction));
  }
}

TEST_CASE("soil bin: settling with the paper's cohesion on packs looser (the old procedure)", "[soil_bin]") {
  dem::SoilBinSpec s = tiny_spec();
  s.settle_surface_energy_factor = 1.0;
  s.settle_friction_factor = 1.0;
  s.settle_rolling_friction_factor = 1.0;
  s.form_bonds = false;
  s.resettle_time = s.relax_time = 0.002;
  dem::Simulation sim;
  const dem::SoilBinReport sticky = dem::build_soil_bin(s, sim, nullptr);
  const dem::SoilBinReport& dense = shared_bin().rep;
  for (std::size_t k = 0; k < dense.layers.size(); ++k) {
    INFO(dense.layers[k].name << ": cohesive settling " << sticky.layers[k].solid_fraction << ", default "
                              << dense.layers[k].solid_fraction);
    CHECK(sticky.layers[k].solid_fraction < dense.layers[k].solid_fraction - 0.05);
  }
}

TEST_CASE("soil bin: generation is deterministic for a seed and thread count", "[soil_bin]") {
  const std::uint64_t h1 = fixtures::hash_state(*shared_bin().sim);
  Built again = build(tiny_spec());
  CHECK(fixtures::hash_state(*again.sim) == h1);
  CHECK(again.rep.settle_steps == shared_bin().rep.settle_steps);
  // and another seed gives another bed
  dem::SoilBinSpec other = tiny_spec(8);
  other.relax_time = other.resettle_time = 0.002;
  Built b8 = build(other);
  CHECK(fixtures::hash_state(*b8.sim) != h1);
}

TEST_CASE("soil bin: an unsettled stage stops with a clear message", "[soil_bin]") {
  dem::SoilBinSpec s = tiny_spec();
  s.settle_max_steps = 30;
  dem::Simulation sim;
  s.form_bonds = false;
  CHECK_THROWS_WITH(dem::build_soil_bin(s, sim, nullptr),
                    Catch::Contains("did not settle") && Catch::Contains("settle_max_steps"));
}

TEST_CASE("soil bin: bonds form and none is longer than the contact-radius rule allows", "[soil_bin]") {
  Built& b = shared_bin();
  const dem::SoilBinReport& r = b.rep;
  REQUIRE(r.bonds_enabled);
  CHECK(r.bonds_formed > r.particles / 2);
  CHECK(r.bonds_active + r.bonds_broken == r.bonds_formed);
  CHECK(r.bonds_per_particle > 1.0);
  // every pair the rule allows got a bond (counted independently of the bond model) ...
  CHECK(r.bonds_formed == r.bond_rule_pairs);
  // ... and the formation distance over (r_i + r_j) never exceeds the factor (1.02 by default)
  CHECK(r.max_bond_gap_ratio > 0.9);
  CHECK(r.max_bond_gap_ratio <= 1.02 + 1e-12);
}

TEST_CASE("soil bin: save -> load -> continue is bit for bit the uninterrupted run", "[soil_bin]") {
  Built& b = shared_bin();
  const fs::path dir = fs::temp_directory_path() / ("soil_bin_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "soil_bin.bin").string();
  const dem::SoilBinSpec spec = tiny_spec();
  // a copy of the built state to continue uninterrupted (the shared bin stays untouched)
  dem::save_soil_bin(path, *b.sim, b.bond_ptr(), spec);
  auto continue_from_file = [&](long long steps) {
    Built c;
    c.bonds = std::make_unique<dem::BondModel>(*c.sim, spec.seed);
    dem::load_soil_bin(path, spec, *c.sim, c.bond_ptr());
    c.sim->run(steps);
    return c;
  };
  Built u = continue_from_file(0);   // the reference: loaded once, then runs 400 steps
  CHECK(fixtures::hash_state(*u.sim) == fixtures::hash_state(*b.sim));
  CHECK(u.sim->time == b.sim->time);
  // reference run of 400 steps; the other run saves after 150, reloads and continues 250
  Built ref = continue_from_file(400);
  Built first = continue_from_file(150);
  const std::string mid = (dir / "mid.bin").string();
  dem::save_soil_bin(mid, *first.sim, first.bond_ptr(), spec);
  Built second;
  second.bonds = std::make_unique<dem::BondModel>(*second.sim, spec.seed);
  dem::load_soil_bin(mid, spec, *second.sim, second.bond_ptr());
  second.sim->run(250);
  CHECK(second.sim->step_count == ref.sim->step_count);
  CHECK(fixtures::hash_state(*second.sim) == fixtures::hash_state(*ref.sim));
  // and the state really moved in those steps (the comparison is not vacuous)
  CHECK(fixtures::hash_state(*ref.sim) != fixtures::hash_state(*b.sim));
  CHECK(second.bonds->active() == ref.bonds->active());
  fs::remove_all(dir);
}

TEST_CASE("soil bin: state files of another case, version or with a bad checksum are refused", "[soil_bin]") {
  Built& b = shared_bin();
  const fs::path dir = fs::temp_directory_path() / ("soil_bin_refuse_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "soil_bin.bin").string();
  const dem::SoilBinSpec spec = tiny_spec();
  dem::save_soil_bin(path, *b.sim, b.bond_ptr(), spec);
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  REQUIRE(bytes.size() > 100);
  auto write = [&](const std::string& p, const std::string& data) {
    std::ofstream f(p, std::ios::binary);
    f.write(data.data(), data.size());
  };
  {   // flipped byte in the payload
    std::string bad = bytes;
    bad[bad.size() / 2] ^= 0x5a;
    write(path + ".bad", bad);
    dem::Simulation s;
    CHECK_THROWS_WITH(dem::load_soil_bin(path + ".bad", spec, s, nullptr), Catch::Contains("checksum"));
  }
  {   // another format version (u32 after the 8-byte magic)
    std::string bad = bytes;
    bad[8] = static_cast<char>(bad[8] + 1);
    write(path + ".ver", bad);
    dem::Simulation s;
    CHECK_THROWS_WITH(dem::load_soil_bin(path + ".ver", spec, s, nullptr), Catch::Contains("version"));
  }
  {   // built with other physics
    dem::SoilBinSpec other = spec;
    other.layers[1].soil_soil.bond.normal_strength *= 2;
    dem::Simulation s;
    CHECK_THROWS_WITH(dem::load_soil_bin(path, other, s, nullptr),
                      Catch::Contains("layers.1.soil_soil.bond_normal_strength"));
  }
  {   // another kind of state file
    dem::Simulation s;
    dem::setup_soil_bin(spec, s);
    s.particles = b.sim->particles;
    s.initialize();
    dem::write_checkpoint(path + ".kind", "scene", s);
    dem::Simulation t;
    CHECK_THROWS_WITH(dem::load_soil_bin(path + ".kind", spec, t, nullptr), Catch::Contains("expected 'soil-bin'"));
  }
  fs::remove_all(dir);
}

TEST_CASE("soil bin: periodic sides wrap the width, and bonds form across the seam", "[soil_bin][periodic]") {
  dem::SoilBinSpec spec = tiny_spec();
  spec.periodic_sides = true;
  Built b = build(spec);
  const dem::Simulation& s = *b.sim;
  for (const auto& w : s.walls) {   // the ends and the bottom only
    CHECK(w.name != "bin_right");
    CHECK(w.name != "bin_left");
  }
  CHECK(s.walls.size() == 3);
  REQUIRE(s.params.periodic.axis == std::array<bool, 3>{false, true, false});
  CHECK(s.params.periodic.length(1) == Approx(spec.width));
  const double hw = 0.5 * spec.width;
  std::size_t seam = 0;
  for (const auto& bd : b.bonds->bonds()) {
    const double dy = s.particles.x[bd.ia].y() - s.particles.x[bd.ib].y();
    if (std::abs(dy) > hw) ++seam;   // only the nearest image makes these two neighbours
  }
  for (const auto& x : s.particles.x) {
    CHECK(x.y() >= -hw - s.skin());
    CHECK(x.y() < hw + s.skin());
  }
  INFO("bonds " << b.rep.bonds_formed << ", across the seam " << seam << ", rule pairs " << b.rep.bond_rule_pairs);
  CHECK(seam > 5);
  CHECK(b.rep.bonds_formed == b.rep.bond_rule_pairs);   // the independent count sees the seam too
  CHECK(b.rep.max_bond_gap_ratio <= 1.02 + 1e-12);
  for (const auto& L : b.rep.layers) CHECK(L.solid_fraction > TINY_MIN_SOLID_FRACTION);
  // the report says which limit chose dt, and the bonds' limits are in it (this bin forms bonds)
  CHECK(b.rep.limiting.find("bond") != std::string::npos);
  CHECK(!b.rep.dt_set_by.empty());
}

TEST_CASE("soil bin: without bonds, no bond limit sets the time step", "[soil_bin]") {
  dem::SoilBinSpec spec = tiny_spec();
  dem::Simulation with_bonds, without;
  spec.form_bonds = true;
  const dem::SoilBinSetup a = dem::setup_soil_bin(spec, with_bonds);
  spec.form_bonds = false;
  const dem::SoilBinSetup b = dem::setup_soil_bin(spec, without);
  INFO("bonded: " << a.time_step.limiting << " " << a.time_step.stable << " s; unbonded: " << b.time_step.limiting << " "
                  << b.time_step.stable << " s");
  CHECK(a.time_step.limiting.find("bond") != std::string::npos);
  CHECK(b.time_step.limiting.find("bond") == std::string::npos);
  CHECK(b.time_step.stable > a.time_step.stable);
  CHECK(!b.time_step.left_out.empty());
  CHECK(without.params.dt >= with_bonds.params.dt);
  CHECK(without.params.dt_set_by == b.time_step.dt_set_by);
}
