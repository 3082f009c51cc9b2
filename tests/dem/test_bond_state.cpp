// Bonding V2 (dem/bonds.hpp): save -> load -> continue bit for bit, two threads run to run, and
// the stable-step check with the bond stiffness (split from test_bonds.cpp, issue #22).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "bond_fixtures.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "fixtures.hpp"

using namespace dem;
using namespace bond_fixtures;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
void breaking_block(Simulation& s, int threads = 1) {
  const int a = fixtures::add_mat(s, "a");
  auto ip = fixtures::frictionless(0.5);
  ip.static_friction = 0.5;
  ip.bond = bond_params(2e9, 1e9, 3e4, 3e4);
  ip.bond.contact_radius_factor = 1.1;
  ip.bond.stiffness_spread = 0.1;
  ip.bond.strength_spread = 0.3;
  s.materials.set_interaction(a, a, ip);
  for (auto& w : make_box("box", Vec3(-2e-3, -2e-3, 0), Vec3(12e-3, 12e-3, 8.5e-3), a)) s.walls.push_back(w);
  s.walls.back().velocity = Vec3(0, 0, -1.0);   // a lid that reaches the block after ~1 ms and crushes it
  lattice(s, 8, 8, 8, 0.5e-3, a, 5, 0.02, 0.3);
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.layer[i] = s.particles.x[i].z() < 4e-3 ? 1 : 0;
  s.params.dt = 5e-7;
  s.params.skin = 0.05e-3;
  s.params.sort_every_rebuilds = 1;
  s.params.threads = threads;
  s.params.parallel_min_particles = 1;
}
}  // namespace

TEST_CASE("bonds: save -> load -> continue is bit for bit the uninterrupted run", "[bonds]") {
  const auto path = std::filesystem::temp_directory_path() / "trench_bonds_ckpt_test.bin";
  const int steps = 3000;
  Simulation a;
  breaking_block(a);
  BondModel ba(a, 9);
  ba.set_formation_time(0);
  a.initialize();
  REQUIRE(ba.formed() > 1000);
  a.run(2 * steps);

  Simulation b;
  breaking_block(b);
  BondModel bb(b, 9);
  bb.set_formation_time(0);
  b.initialize();
  b.run(steps);
  write_checkpoint(path.string(), "bonds-test", b, bb.serialize());

  Simulation c;
  breaking_block(c);
  BondModel bc(c, 9);
  bc.set_formation_time(0);   // already formed in the saved state: must not form again
  const std::string extra = read_checkpoint(path.string(), "bonds-test", c);
  bc.deserialize(extra);
  REQUIRE(bc.formed() == bb.formed());
  c.run(steps);
  INFO("bonds formed " << ba.formed() << ", broken " << ba.broken() << " (at the checkpoint " << bb.broken()
                       << "), rebuilds " << a.rebuilds);
  REQUIRE(a.rebuilds > 5);
  REQUIRE(bb.broken() > 0);
  REQUIRE(ba.broken() > bb.broken());   // bonds broke after the checkpoint, too
  REQUIRE(fixtures::hash_state(a) == fixtures::hash_state(c));
  REQUIRE(ba.serialize() == bc.serialize());
  REQUIRE(ba.broken_by_layer() == bc.broken_by_layer());
  std::size_t by_layer = 0;
  for (auto k : ba.broken_by_layer()) by_layer += k;
  REQUIRE(by_layer == ba.broken());
  REQUIRE(ba.active() + ba.broken() == ba.formed());

  // refusals
  Simulation d;
  breaking_block(d);
  BondModel bd(d, 9);
  std::string bad = extra;
  bad[0] = 'X';
  REQUIRE_THROWS_WITH(bd.deserialize(bad), Catch::Contains("bad magic"));
  REQUIRE_THROWS_WITH(bd.deserialize(extra.substr(0, extra.size() - 5)), Catch::Contains("bond state"));
  std::string ver = extra;
  ver[8] = 7;
  REQUIRE_THROWS_WITH(bd.deserialize(ver), Catch::Contains("version 7"));
  d.particles.id[0] = 100000;   // a bonded particle that the case does not have
  REQUIRE_THROWS_WITH(bd.deserialize(extra), Catch::Contains("not in the simulation"));
  std::filesystem::remove(path);
}

TEST_CASE("bonds: deterministic run to run with two threads", "[bonds]") {
  std::uint64_t h[2];
  std::string st[2];
  for (int k = 0; k < 2; ++k) {
    Simulation s;
    breaking_block(s, 2);
    BondModel bm(s, 9);
    bm.form_bonds();
    s.initialize();
    s.run(1500);
    h[k] = fixtures::hash_state(s);
    st[k] = bm.serialize();
  }
  REQUIRE(h[0] == h[1]);
  REQUIRE(st[0] == st[1]);
}

TEST_CASE("bonds: the stable-step check includes the bond stiffness", "[bonds]") {
  SECTION("a dt too large for stiff bonds is refused naming the bond") {
    Simulation s;
    bonded_pair(s, bond_params(1e13, 5e12), 2e-7);
    BondModel bm(s, 1);
    REQUIRE(bm.form_bonds() == 1);
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    Simulation u;   // the same pair without the bond accepts that dt
    BondParams off = bond_params(1e13, 5e12);
    off.enabled = false;
    bonded_pair(u, off, 2e-7);
    REQUIRE_NOTHROW(u.initialize());
    Simulation q;   // and so does a softer bond
    bonded_pair(q, bond_params(1e10, 5e9), 2e-7);
    BondModel qm(q, 1);
    qm.form_bonds();
    REQUIRE_NOTHROW(q.initialize());
    REQUIRE(q.time_step_report().limiting.find("bond") != std::string::npos);
  }
  SECTION("bond limits count only where bonds exist or can form") {
    // bond-enabled law, no bond model: no bond can act, the limit is left out and said so
    Simulation s;
    bonded_pair(s, bond_params(1e13, 5e12), 2e-7);
    REQUIRE_NOTHROW(s.initialize());
    REQUIRE(s.time_step_report().limiting.find("bond") == std::string::npos);
    REQUIRE(s.time_step_report().left_out.size() == 1);
    REQUIRE_THAT(s.time_step_report().left_out[0], Catch::Contains("bond") && Catch::Contains("no bond exists"));
    for (const auto& l : s.time_step_report().limits) REQUIRE(l.what.rfind("bond", 0) != 0);
    // a bond model that has not formed and has no formation time: still none
    Simulation m;
    bonded_pair(m, bond_params(1e13, 5e12), 2e-7);
    BondModel mm(m, 1);
    REQUIRE_NOTHROW(m.initialize());
    // forming them afterwards re-checks: the bonds' limit now refuses that dt
    REQUIRE_THROWS_WITH(mm.form_bonds(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    // a formation time makes them count from the start
    Simulation f;
    bonded_pair(f, bond_params(1e13, 5e12), 2e-7);
    BondModel fm(f, 1);
    fm.set_formation_time(0.0);
    REQUIRE_THROWS_WITH(f.initialize(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    // after every bond broke... the pair of materials holds no active bond: a fresh report leaves
    // the limit out again (dt is never raised during a run, only the report changes)
    Simulation b;
    bonded_pair(b, bond_params(1e10, 5e9, 1.0, 1.0), 1e-7);
    b.particles.v[1] = Vec3(1.0, 0, 0);
    BondModel bb(b, 1);
    bb.form_bonds();
    b.initialize();
    REQUIRE(b.time_step_report().limiting.find("bond") != std::string::npos);
    b.run(50);
    REQUIRE(bb.active() == 0);
    REQUIRE(b.time_step_report_at(b.params.dt).limiting.find("bond") == std::string::npos);
  }
  SECTION("choose_time_step names what chose dt") {
    TimeStepReport r;
    r.rayleigh = 1e-4;
    r.stable = 1e-4;
    r.limiting = "hertz soil-soil";
    REQUIRE(choose_time_step(r, 0.15, 0.3) == Approx(1.5e-5));
    REQUIRE_THAT(r.dt_set_by, Catch::Contains("Rayleigh"));
    REQUIRE(choose_time_step(r, 0.5, 0.3) == Approx(0.27e-4));
    REQUIRE_THAT(r.dt_set_by, Catch::Contains("stable step") && Catch::Contains("hertz soil-soil"));
  }
  // The twist and bending limits must be the real stability limits of those modes: the pure mode
  // of a bonded pair stays bounded just below the reported limit and grows just above it.
  for (const bool bending : {false, true}) {
    auto amplitude = [&](double factor) {
      Simulation s;
      bonded_pair(s, bond_params(1e10, bending ? 2e9 : 8e9), 1e-6);
      s.params.force_time_step = true;
      auto rep = compute_time_step_report(s.particles, s.materials, s.walls, 1e-6, 2.0);
      double lim = 0;
      for (const auto& l : rep.limits)
        if (l.what.rfind(bending ? "bond bending" : "bond twist", 0) == 0) lim = l.step;
      REQUIRE(lim > 0);
      s.params.dt = factor * lim;
      const double W = 1.0;
      if (bending) {   // antisymmetric rotation about z: the bond points do not slide
        s.particles.w[0] = Vec3(0, 0, W);
        s.particles.w[1] = Vec3(0, 0, -W);
      } else {
        s.particles.w[1] = Vec3(W, 0, 0);
      }
      BondModel bm(s, 1);
      bm.form_bonds();
      s.initialize();
      double wmax = 0;
      for (int k = 0; k < 3000 && wmax < 1e6; ++k) {
        s.step();
        wmax = std::max(wmax, s.particles.w[0].norm());
      }
      return wmax / W;
    };
    const double below = amplitude(0.98), above = amplitude(1.02);
    INFO((bending ? "bending" : "twist") << ": spin amplitude at 0.98 x limit " << below << ", at 1.02 x " << above);
    REQUIRE(below < 2);
    REQUIRE(above > 1e3);
  }
}
