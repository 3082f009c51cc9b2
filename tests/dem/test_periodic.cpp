// Periodic boundaries (dem/periodic.hpp, issue #19 §1): closed-form and mirror checks.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <random>

#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "dem/simulation.hpp"
#include "fixtures.hpp"

using dem::Simulation;
using dem::Vec3;

namespace {

// Frictional, damped, rolling-resistant interaction: every history term is exercised.
dem::InteractionParams sticky() {
  dem::InteractionParams p;
  p.restitution = 0.5;
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = dem::RollingModel::ElasticPlastic;
  return p;
}

dem::PeriodicBox ybox(double lo, double hi) {
  dem::PeriodicBox b;
  b.axis = {false, true, false};
  b.lo = Vec3(0, lo, 0);
  b.hi = Vec3(0, hi, 0);
  return b;
}

Vec3 by_id(const Simulation& s, dem::Id id, const std::vector<Vec3>& a) {
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.id[i] == id) return a[i];
  FAIL("no id " << id);
  return Vec3::Zero();
}

// Two spheres in an oblique, spinning collision with the contact at y = yc (centres either side
// along y), in a box periodic along y over [0, 0.1).
void oblique_pair(Simulation& s, double yc, bool periodic) {
  const double r = 0.005;
  const int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, sticky());
  s.particles.add(1, r, 2500, a, Vec3(0.01, yc - 0.99 * r, 0.02), Vec3(0.05, 0.3, 0.0), Vec3(0, 0, 20));
  s.particles.add(2, r, 2500, a, Vec3(0.01, yc + 0.99 * r, 0.02), Vec3(-0.05, -0.3, 0.02), Vec3(5, 0, -10));
  s.params.gravity = Vec3(0, 0, -9.81);
  s.params.dt = 2e-6;
  s.params.skin = 0.002;
  if (periodic) s.params.periodic = ybox(0.0, 0.1);
  // wrap the initial positions into the box (the case file gives them inside)
  for (auto& x : s.particles.x) x = s.params.periodic.wrap(x);
}

}  // namespace

TEST_CASE("periodic: minimum image and wrap in closed form", "[periodic]") {
  const dem::PeriodicBox b = ybox(-0.3, 0.3);
  REQUIRE(b.min_image(Vec3(0.1, 0.55, 0.2)).isApprox(Vec3(0.1, -0.05, 0.2), 1e-15));
  REQUIRE(b.min_image(Vec3(0, -0.59, 0))[1] == Approx(0.01).margin(1e-15));
  REQUIRE(b.wrap(Vec3(5, 0.31, -2))[1] == Approx(-0.29).margin(1e-15));
  REQUIRE(b.wrap(Vec3(5, 0.31, -2))[0] == 5);   // non-periodic axes untouched
  REQUIRE(b.wrap(Vec3(0, -1.5, 0))[1] == Approx(-0.3).margin(1e-12));   // -1.5 + 2 periods of 0.6
  REQUIRE(b.inside(b.wrap(Vec3(0, 123.456, 0))));
  REQUIRE(b.axes_text() == "y");
}

TEST_CASE("periodic: a pair across the boundary has the interior pair's force history", "[periodic]") {
  Simulation in, across;
  oblique_pair(in, 0.05, true);       // the contact in the middle of the box
  oblique_pair(across, 0.0, true);    // the contact on the seam y = 0 = 0.1
  in.initialize();
  across.initialize();
  REQUIRE(across.neighbor_pairs() == 1);
  double fmax = 0, worst = 0;
  int touching_steps = 0;
  for (int k = 0; k < 4000; ++k) {
    in.step();
    across.step();
    const Vec3 fi = by_id(in, 1, in.particles.f), fa = by_id(across, 1, across.particles.f);
    const Vec3 ti = by_id(in, 2, in.particles.t), ta = by_id(across, 2, across.particles.t);
    fmax = std::max(fmax, fi.norm());
    worst = std::max({worst, (fi - fa).norm(), (ti - ta).norm() / 0.005});
    touching_steps += in.contact_count() > 0;
  }
  INFO("largest force " << fmax << " N, largest difference " << worst << " N, " << touching_steps << " steps in contact");
  REQUIRE(touching_steps > 50);          // the collision did happen
  REQUIRE(fmax > 1e-3);
  REQUIRE(worst <= 1e-9 * fmax);         // the same history to round-off
  // the velocities agree too, and the positions differ by the shift of the set-up modulo the period
  const Vec3 v1 = by_id(in, 1, in.particles.v), v2 = by_id(across, 1, across.particles.v);
  REQUIRE((v1 - v2).norm() <= 1e-9 * v1.norm());
  const Vec3 d = across.params.periodic.min_image(by_id(in, 1, in.particles.x) - by_id(across, 1, across.particles.x));
  REQUIRE(std::abs(std::abs(d[1]) - 0.05) < 1e-9);   // half a period apart
}

TEST_CASE("periodic: a particle passing through keeps its momentum", "[periodic]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, sticky());
  s.params.gravity.setZero();
  s.params.dt = 1e-5;
  s.params.skin = 0.002;
  s.params.periodic = ybox(0.0, 0.1);
  s.particles.add(1, 0.005, 2500, a, Vec3(0, 0.09, 0), Vec3(0.1, 3.0, -0.2), Vec3(1, 2, 3));
  s.initialize();
  const Vec3 v0 = s.particles.v[0], w0 = s.particles.w[0];
  s.run(20000);   // 0.2 s at 3 m/s: 6 periods
  REQUIRE(s.particles.v[0] == v0);
  REQUIRE(s.particles.w[0] == w0);
  REQUIRE(s.rebuilds > 6);
  // unwrapped, the particle went 0.6 m in y: its wrapped position agrees with that
  const double y = s.particles.x[0].y();
  REQUIRE(y >= -0.001);
  REQUIRE(y < 0.101);
  REQUIRE(std::abs(s.params.periodic.min_image(Vec3(0, y - (0.09 + 3.0 * s.time), 0))[1]) < 1e-9);
  REQUIRE(s.particles.x[0].x() == Approx(0.1 * s.time).epsilon(1e-9));
}

TEST_CASE("periodic: a periodic gas conserves total momentum", "[periodic]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, sticky());
  s.params.gravity.setZero();
  s.params.dt = 2e-6;
  s.params.periodic.axis = {true, true, true};
  s.params.periodic.lo = Vec3::Zero();
  s.params.periodic.hi = Vec3::Constant(0.06);
  // 300 spheres of 2 mm on a jittered lattice (no initial overlaps), random velocities
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  dem::Id id = 1;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 6; ++k) {
        const Vec3 x(0.06 * (i + 0.5) / 7, 0.06 * (j + 0.5) / 7, 0.06 * (k + 0.5) / 6);
        s.particles.add(id++, 0.002 * (1 + 0.2 * u(rng)), 2500, a, x + Vec3(u(rng), u(rng), u(rng)) * 5e-4,
                        Vec3(u(rng), u(rng), u(rng)) * 2.0, Vec3(u(rng), u(rng), u(rng)) * 50.0);
      }
  auto momentum = [&] {
    Vec3 p = Vec3::Zero();
    for (std::size_t i = 0; i < s.particles.size(); ++i) p += s.particles.mass[i] * s.particles.v[i];
    return p;
  };
  double pscale = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) pscale += s.particles.mass[i] * s.particles.v[i].norm();
  const Vec3 p0 = momentum();
  s.initialize();
  long long contacts = 0, seam = 0;
  for (int k = 0; k < 5000; ++k) {
    s.step();
    contacts += static_cast<long long>(s.contact_count());
    if (k % 50 == 0)   // contacts whose raw separation crosses a seam
      for (std::size_t i = 0; i < s.particles.size(); ++i)
        for (std::uint32_t q = s.neighbor_list().offset[i]; q < s.neighbor_list().offset[i + 1]; ++q) {
          const auto j = s.neighbor_list().nbr[q];
          if ((s.particles.x[i] - s.particles.x[j]).cwiseAbs().maxCoeff() > 0.03) ++seam;
        }
  }
  INFO("contact-steps " << contacts << ", pairs across a seam " << seam << ", |p - p0| " << (momentum() - p0).norm()
                        << " of " << pscale);
  REQUIRE(contacts > 1000);
  REQUIRE(seam > 10);
  REQUIRE((momentum() - p0).norm() <= 1e-12 * pscale);
  for (const auto& x : s.particles.x) REQUIRE(x.allFinite());
}

TEST_CASE("periodic: the neighbour list through the seam equals the all-pairs minimum-image search", "[periodic]") {
  for (const bool brute : {false, true}) {
    Simulation s;
    const int a = fixtures::add_mat(s, "a");
    s.materials.set_interaction(a, a, fixtures::frictionless(0.5));
    s.params.gravity.setZero();
    s.params.dt = 1e-6;
    s.params.periodic.axis = {true, false, true};
    s.params.periodic.lo = Vec3(0, 0, 0);
    s.params.periodic.hi = Vec3(0.05, 0, 0.04);
    fixtures::random_cloud(s, 400, 0.04, 0.0015, 0.3, 11, a);
    for (auto& x : s.particles.x) x = s.params.periodic.wrap(Vec3(x.x() * 1.25, x.y(), x.z()));
    s.brute_force_neighbors = brute;
    s.params.sort_every_rebuilds = 0;
    s.initialize();
    std::vector<std::pair<dem::Id, dem::Id>> pairs;
    const auto& nl = s.neighbor_list();
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      for (std::uint32_t q = nl.offset[i]; q < nl.offset[i + 1]; ++q)
        pairs.emplace_back(std::min(s.particles.id[i], s.particles.id[nl.nbr[q]]),
                           std::max(s.particles.id[i], s.particles.id[nl.nbr[q]]));
    std::sort(pairs.begin(), pairs.end());
    static std::vector<std::pair<dem::Id, dem::Id>> first;
    if (!brute) {
      first = pairs;
      REQUIRE(pairs.size() > 100);
    } else {
      REQUIRE(pairs == first);
    }
  }
}

TEST_CASE("periodic: a bonded beam across the boundary matches the interior one", "[periodic][bonds]") {
  auto beam = [](Simulation& s, double y0) {
    const int a = fixtures::add_mat(s, "a");
    dem::InteractionParams p = fixtures::frictionless(0.5);
    p.bond.enabled = true;
    p.bond.normal_stiffness = 1e10;
    p.bond.shear_stiffness = 5e9;
    p.bond.normal_strength = 1e12;
    p.bond.shear_strength = 1e12;
    p.bond.disk_scale = 1.0;
    p.bond.contact_radius_factor = 1.02;
    s.materials.set_interaction(a, a, p);
    const double r = 0.002;
    for (int k = 0; k < 6; ++k)   // a beam of 6 touching spheres along y
      s.particles.add(k + 1, r, 2500, a, Vec3(0.01, y0 + 2 * r * k, 0.01));
    s.particles.v[5] = Vec3(0.02, 0, 0.01);   // its end pushed sideways: bending and shear
    s.particles.w[0] = Vec3(0, 3, 0);          // and twisted at the other
    s.params.gravity.setZero();
    s.params.dt = 1e-7;
    s.params.skin = 0.001;
    s.params.periodic = ybox(0.0, 0.1);
    for (auto& x : s.particles.x) x = s.params.periodic.wrap(x);
  };
  Simulation in, across;
  beam(in, 0.04);
  beam(across, 0.095);   // spheres 1-3 below the seam y = 0.1, 4-6 above it (wrapped to y ~ 0)
  dem::BondModel bi(in, 3), ba(across, 3);
  REQUIRE(bi.form_bonds() == 5);
  REQUIRE(ba.form_bonds() == 5);
  in.initialize();
  across.initialize();
  in.run(3000);
  across.run(3000);
  REQUIRE(bi.active() == 5);
  REQUIRE(ba.active() == 5);
  double vmax = 0, dv = 0, dw = 0;
  for (dem::Id id = 1; id <= 6; ++id) {
    const Vec3 v1 = by_id(in, id, in.particles.v), v2 = by_id(across, id, across.particles.v);
    const Vec3 w1 = by_id(in, id, in.particles.w), w2 = by_id(across, id, across.particles.w);
    vmax = std::max(vmax, v1.norm());
    dv = std::max(dv, (v1 - v2).norm());
    dw = std::max(dw, (w1 - w2).norm() * 0.002);
  }
  INFO("largest speed " << vmax << ", largest velocity difference " << dv << ", spin x r " << dw);
  REQUIRE(vmax > 1e-3);
  REQUIRE(dv <= 1e-9 * vmax);
  REQUIRE(dw <= 1e-9 * vmax);
  double fscale = 0, fdiff = 0;
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& b1 = bi.bonds()[k];
    const auto& b2 = ba.bonds()[k];
    REQUIRE(b1.a == b2.a);
    REQUIRE(b1.b == b2.b);
    fscale = std::max({fscale, b1.state.Fn.norm(), b1.state.Ft.norm(), b1.state.Mt.norm() / 0.002});
    fdiff = std::max({fdiff, (b1.state.Fn - b2.state.Fn).norm(), (b1.state.Ft - b2.state.Ft).norm(),
                      (b1.state.Mt - b2.state.Mt).norm() / 0.002, (b1.state.Mn - b2.state.Mn).norm() / 0.002});
  }
  INFO("largest bond force " << fscale << " N, largest difference " << fdiff << " N");
  REQUIRE(fscale > 1e-6);
  REQUIRE(fdiff <= 1e-9 * fscale);
}

TEST_CASE("periodic: bad boxes, particles outside, and walls that cut the period are refused", "[periodic]") {
  auto base = [](Simulation& s) {
    const int a = fixtures::add_mat(s, "a");
    s.materials.set_interaction(a, a, fixtures::frictionless(0.5));
    s.params.gravity.setZero();
    s.params.dt = 1e-6;
    s.params.skin = 0.001;
    s.params.periodic = ybox(0.0, 0.1);
    s.particles.add(1, 0.005, 2500, a, Vec3(0, 0.05, 0));
  };
  {
    Simulation s;
    base(s);
    s.params.periodic.hi[1] = 0.02;   // < 2 x (2 x 5 mm + 1 mm) = 22 mm
    s.particles.x[0][1] = 0.01;
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("period") && Catch::Contains("shorter than twice"));
  }
  {
    Simulation s;
    base(s);
    s.particles.x[0][1] = 0.1;   // the upper bound belongs to the next period
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("particle 1") && Catch::Contains("outside the periodic box"));
  }
  {
    Simulation s;
    base(s);
    s.params.periodic.hi[1] = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("bounds must be finite"));
  }
  {
    Simulation s;
    base(s);
    dem::Wall w;
    w.name = "side";
    w.material = 0;
    w.point = Vec3(0, 0.0, 0);
    w.normal = Vec3(0, 1, 0);   // cuts the periodic y axis
    s.walls.push_back(w);
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("wall 'side'") && Catch::Contains("not invariant"));
  }
  {
    Simulation s;
    base(s);
    dem::Wall w;
    w.name = "floor";
    w.material = 0;
    w.point = Vec3(0, 0, -0.005);
    w.normal = Vec3(0, 0, 1);   // parallel to y: allowed
    s.walls.push_back(w);
    REQUIRE_NOTHROW(s.initialize());
  }
}

TEST_CASE("periodic: a checkpoint keeps the box and resumes bit for bit", "[periodic]") {
  const std::string path = (std::filesystem::temp_directory_path() / "trench_periodic_ckpt.state").string();
  auto make = [](Simulation& s) {
    const int a = fixtures::add_mat(s, "a");
    s.materials.set_interaction(a, a, sticky());
    s.params.gravity = Vec3(0, 0, -9.81);
    s.params.dt = 2e-6;
    s.params.periodic.axis = {true, true, false};
    s.params.periodic.lo = Vec3(0, 0, 0);
    s.params.periodic.hi = Vec3(0.04, 0.04, 0);
    dem::Wall floor;
    floor.name = "floor";
    floor.material = a;
    floor.point = Vec3::Zero();
    floor.normal = Vec3::UnitZ();
    s.walls.push_back(floor);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    dem::Id id = 1;
    for (int i = 0; i < 5; ++i)   // 150 spheres of 1.5 mm on a jittered 8 mm lattice, falling and jostling
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 6; ++k)
          s.particles.add(id++, 0.0015 * (1 + 0.2 * u(rng)), 2500, a,
                          Vec3(0.008 * (i + 0.5), 0.008 * (j + 0.5), 0.003 + 0.008 * k) + Vec3(u(rng), u(rng), u(rng)) * 5e-4,
                          Vec3(u(rng), u(rng), u(rng)) * 0.5);
  };
  Simulation ref;
  make(ref);
  ref.initialize();
  ref.run(3000);
  Simulation first;
  make(first);
  first.initialize();
  first.run(1234);
  dem::write_checkpoint(path, "scene", first);
  Simulation resumed;
  make(resumed);
  dem::read_checkpoint(path, "scene", resumed);
  resumed.run(3000 - 1234);
  REQUIRE(fixtures::hash_state(resumed) == fixtures::hash_state(ref));
  // a case with another box refuses the state
  Simulation other;
  make(other);
  other.params.periodic.hi[0] = 0.05;
  REQUIRE_THROWS_WITH(dem::read_checkpoint(path, "scene", other), Catch::Contains("periodic box"));
  std::filesystem::remove(path);
}
