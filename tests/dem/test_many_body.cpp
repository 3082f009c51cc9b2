// Many-body checks: conservation laws, neighbour lists against all-pairs search, history
// across rebuilds and re-sorts, determinism, the time-step guard.
#include <catch2/catch.hpp>
#include <cmath>

#include "fixtures.hpp"

using namespace dem;
using Catch::Matchers::WithinRel;
using Catch::Matchers::WithinAbs;

namespace {
// Hertz elastic energy of all touching pairs and wall contacts: 8/15 E* sqrt(R*) delta^2.5.
double elastic_energy(const Simulation& s) {
  const auto& p = s.particles;
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = p.radius[i] + p.radius[j] - (p.x[i] - p.x[j]).norm();
      if (d <= 0) continue;
      const double R = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      e += 8.0 / 15.0 * s.materials.law(p.material[i], p.material[j]).E_star * std::sqrt(R) * std::pow(d, 2.5);
    }
    for (const auto& w : s.walls) {
      Vec3 n;
      double dist;
      if (!w.closest(p.x[i], n, dist)) continue;
      const double d = p.radius[i] - dist;
      if (d <= 0) continue;
      e += 8.0 / 15.0 * s.materials.law(p.material[i], w.material).E_star * std::sqrt(p.radius[i]) * std::pow(d, 2.5);
    }
  }
  return e;
}

void dense_box(Simulation& s, int n, unsigned seed, const InteractionParams& p, double L = 0.012) {
  int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, p);
  fixtures::random_cloud(s, n, L, 0.6e-3, 0.2, seed, a, 0.3);
  for (auto& w : make_box("box", Vec3::Zero(), Vec3::Constant(L), a)) s.walls.push_back(w);
}
}  // namespace

TEST_CASE("Energy is conserved in an undamped, frictionless many-body box", "[dem][conservation]") {
  Simulation s;
  dense_box(s, 300, 3, fixtures::frictionless(1.0));
  s.params.dt = 2e-7;
  s.params.gravity.setZero();
  s.initialize();
  const double e0 = s.kinetic_energy() + elastic_energy(s);
  REQUIRE(e0 > 0);
  s.run(20000);
  REQUIRE(s.rebuilds > 5);
  const double e1 = s.kinetic_energy() + elastic_energy(s);
  REQUIRE_THAT(e1, WithinRel(e0, 2e-4));
}

TEST_CASE("Linear and angular momentum are conserved in a free cluster", "[dem][conservation]") {
  for (bool rolling : {false, true}) {
    Simulation s;
    int a = fixtures::add_mat(s, "a");
    auto p = fixtures::frictionless(0.4);
    p.static_friction = 0.5;
    if (rolling) {
      p.rolling_friction = 0.1;
      p.rolling_model = RollingModel::ConstantTorque;
    }
    p.surface_energy = 0.05;
    s.materials.set_interaction(a, a, p);
    // monodisperse with rolling friction: the constant torques of a pair cancel only for equal lever arms
    fixtures::random_cloud(s, 200, 0.01, 0.6e-3, rolling ? 0.0 : 0.2, 11, a, 0.5);
    s.params.dt = 2e-7;
    s.params.gravity.setZero();
    auto momenta = [&](Vec3& P, Vec3& L) {
      P.setZero();
      L.setZero();
      for (std::size_t i = 0; i < s.particles.size(); ++i) {
        P += s.particles.mass[i] * s.particles.v[i];
        L += s.particles.mass[i] * s.particles.x[i].cross(s.particles.v[i]) + s.particles.inertia[i] * s.particles.w[i];
      }
    };
    s.initialize();
    Vec3 P0, L0, P1, L1;
    momenta(P0, L0);
    s.run(5000);
    REQUIRE(s.contact_count() > 0);
    momenta(P1, L1);
    double pscale = 0, lscale = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      pscale += s.particles.mass[i] * 0.5;
      lscale += s.particles.mass[i] * 0.5 * 0.01;
    }
    REQUIRE((P1 - P0).norm() < 1e-12 * pscale);
    REQUIRE((L1 - L0).norm() < 1e-12 * lscale);
  }
}

TEST_CASE("Neighbour lists of any skin give the forces of an all-pairs search", "[dem][neighbor]") {
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.surface_energy = 0.1;
  // no re-sort: the particle order then stays the same and the forces must agree bit for bit
  std::vector<std::uint64_t> hashes;
  std::vector<long long> rebuilds;
  for (double skin : {0.0, 0.02e-3, 0.3e-3, 2e-3}) {
    Simulation s;
    dense_box(s, 400, 5, p, 0.01);
    s.params.dt = 2e-7;
    s.params.sort_every_rebuilds = 0;
    s.brute_force_neighbors = skin == 0.0;
    s.params.skin = skin == 0.0 ? 1e-9 : skin;
    s.initialize();
    s.run(3000);
    REQUIRE(s.contact_count() > 100);
    hashes.push_back(fixtures::hash_state(s));
    rebuilds.push_back(s.rebuilds);
  }
  for (auto h : hashes) REQUIRE(h == hashes[0]);
  REQUIRE(rebuilds[0] >= 3000);          // brute force with a tiny skin rebuilds every step
  REQUIRE(rebuilds[3] < rebuilds[2]);
}

TEST_CASE("Contact history survives rebuilds and Morton re-sorting", "[dem][neighbor]") {
  // Isolated adhering pairs that slide and spin on each other while drifting through the box:
  // each sphere has a single contact, so the summation order cannot matter and a run with a
  // re-sort at every rebuild must match a run without re-sorting bit for bit, which it only does
  // if the tangential and rolling springs and the adhesion flags follow the particles.
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  p.rolling_friction = 0.2;
  p.rolling_model = RollingModel::ElasticPlastic;
  p.surface_energy = 0.5;
  std::vector<std::uint64_t> h;
  for (int sort_every : {0, 1}) {
    Simulation s;
    int a = fixtures::add_mat(s, "a");
    s.materials.set_interaction(a, a, p);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-1, 1);
    const double r = 0.5e-3;
    for (int k = 0; k < 60; ++k) {
      Vec3 c(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
      Vec3 drift(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
      Vec3 n = Vec3(u(rng), u(rng), u(rng)).normalized();
      Vec3 t = n.cross(Vec3(u(rng), u(rng), u(rng))).normalized();
      s.particles.add(2 * k + 1, r, 2500, a, c - (r - 1e-7) * n, drift + 0.02 * t);
      s.particles.add(2 * k + 2, r, 2500, a, c + (r - 1e-7) * n, drift - 0.02 * t);
    }
    s.params.gravity.setZero();
    s.params.dt = 1e-7;
    s.params.skin = 0.02e-3;
    s.params.sort_every_rebuilds = sort_every;
    s.initialize();
    s.run(4000);
    REQUIRE(s.rebuilds > 20);
    REQUIRE(s.contact_count() == 60);   // every pair still adheres
    std::size_t loaded = 0;
    for (std::size_t k = 0; k < s.pair_history().size(); ++k) loaded += s.pair_history().value<Vec3>(k, "shear").norm() > 0;
    REQUIRE(loaded == 60);              // and every one carries a tangential spring
    h.push_back(fixtures::hash_state(s));
  }
  REQUIRE(h[0] == h[1]);
}

TEST_CASE("Particles removed and added between steps keep the survivors' contact history", "[dem][neighbor]") {
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  Simulation s;
  dense_box(s, 600, 13, p, 0.01);
  s.params.dt = 2e-7;
  s.initialize();
  s.run(1500);
  auto before = s.save_contacts();
  // remove every fifth particle by id, add two new ones far away
  std::vector<char> gone(s.particles.size(), 0);
  for (std::size_t i = 0; i < gone.size(); ++i) gone[i] = s.particles.id[i] % 5 == 0;
  s.particles.remove_if(gone);
  s.particles.add(100001, 0.5e-3, 2500, 0, Vec3(0.005, 0.005, 0.009));
  s.particles.add(100002, 0.5e-3, 2500, 0, Vec3(0.007, 0.005, 0.009));
  s.invalidate_lists();
  s.step();
  auto after = s.save_contacts();
  std::size_t kept = 0, expected = 0;
  for (std::size_t m = 0; m < before.size(); ++m) {
    const auto& c = before.ids[m];
    const Vec3 cs = before.records.value<Vec3>(m, "shear");
    if (c.b < 0 || c.a % 5 == 0 || c.b % 5 == 0 || cs.norm() == 0) continue;
    ++expected;
    for (std::size_t q = 0; q < after.size(); ++q)
      if (after.ids[q].a == c.a && after.ids[q].b == c.b) {
        // one more step of sliding: the spring changed a little, not reset
        if ((after.records.value<Vec3>(q, "shear") - cs).norm() < 0.5 * cs.norm()) ++kept;
        break;
      }
  }
  REQUIRE(expected > 100);
  REQUIRE(kept >= 0.95 * expected);
  s.run(200);
  REQUIRE(s.particles.size() == 600 - 120 + 2);
}

TEST_CASE("Results are identical run to run for a fixed thread count", "[dem][determinism]") {
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.surface_energy = 0.05;
  for (int threads : {1, 2}) {
    std::uint64_t h[2];
    for (int run = 0; run < 2; ++run) {
      Simulation s;
      dense_box(s, 1500, 21, p, 0.02);
      s.params.dt = 2e-7;
      s.params.threads = threads;
      s.params.parallel_min_particles = 100;
      s.initialize();
      s.run(1500);
      h[run] = fixtures::hash_state(s);
    }
    REQUIRE(h[0] == h[1]);
  }
}

TEST_CASE("A time step beyond the stable fraction is refused with both numbers", "[dem][timestep]") {
  Simulation s;
  fixtures::two_spheres(s, 1e-3, 0, 0.1, fixtures::frictionless(0.5));
  s.params.dt = 1e-3;
  try {
    s.initialize();
    FAIL("expected a refusal");
  } catch (const std::invalid_argument& e) {
    std::string m = e.what();
    REQUIRE(m.find("time step too large") != std::string::npos);
    REQUIRE(m.find("0.001") != std::string::npos);
    REQUIRE(m.find("stable step") != std::string::npos);
  }
  Simulation f;
  fixtures::two_spheres(f, 1e-3, 0, 0.1, fixtures::frictionless(0.5));
  f.params.dt = 1e-3;
  f.params.force_time_step = true;
  REQUIRE_NOTHROW(f.initialize());
  // Rayleigh step, EDEM's formula
  const double G = 1e7 / 2.6;
  REQUIRE_THAT(f.time_step_report().rayleigh,
               WithinRel(M_PI * 1e-3 * std::sqrt(2500 / G) / (0.1631 * 0.3 + 0.8766), 1e-12));
  REQUIRE(f.time_step_report().stable <= f.time_step_report().rayleigh);
}
