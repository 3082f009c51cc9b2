#pragma once
// What the Bonding V2 tests share (tests/dem/test_bonds.cpp, test_bond_formation.cpp,
// test_bond_state.cpp; split of test_bonds.cpp, issue #22).
//
// Set-up of the two-body tests: equal spheres r = 1 mm, density 2500 kg/m^3, E = 1e7 Pa, nu = 0.3,
// frictionless base law with e = 1, no gravity; centres 2r x 1.01 apart (a gap of 0.02 r, so the
// Hertz base law never engages), bonds formed with contact_radius_factor 1.02. R_b = r,
// A = pi r^2, J = pi r^4 / 2. Particle ids 1 (at -x) and 2 (at +x); the bond's "i" is id 1, its
// axis n = (x_1 - x_2)/|.| = -x.
//
// Kinematic drive ("drive"): after each step the driven velocities are reset and the forces that
// the next first half kick would use are zeroed, so the particles move exactly as prescribed and
// the bond sees a known relative displacement; the force the bond produced is read from
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "dem/bonds.hpp"
#include "fixtures.hpp"

namespace bond_fixtures {

using namespace dem;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double r0 = 1e-3, rho = 2500;
inline const double L0 = 2 * r0 * 1.01;   // centre distance of the bonded pair
inline const double A0 = kPi * r0 * r0, J0 = kPi * r0 * r0 * r0 * r0 / 2;
inline const double m0 = rho * 4.0 / 3.0 * kPi * r0 * r0 * r0;

inline BondParams bond_params(double Sn = 1e10, double St = 5e9, double sig = 1e9, double tau = 1e9) {
  BondParams b;
  b.enabled = true;
  b.normal_stiffness = Sn;
  b.shear_stiffness = St;
  b.normal_strength = sig;
  b.shear_strength = tau;
  b.disk_scale = 1.0;
  b.contact_radius_factor = 1.02;
  return b;
}

inline void bonded_pair(Simulation& s, const BondParams& b, double dt) {
  const int a = fixtures::add_mat(s, "a");
  auto p = fixtures::frictionless(1.0);
  p.bond = b;
  s.materials.set_interaction(a, a, p);
  s.particles.add(1, r0, rho, a, Vec3(-L0 / 2, 0, 0));
  s.particles.add(2, r0, rho, a, Vec3(L0 / 2, 0, 0));
  s.params.gravity.setZero();
  s.params.dt = dt;
}

inline Index idx(const Simulation& s, Id id) {
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.id[i] == id) return static_cast<Index>(i);
  FAIL("no particle id " << id);
  return -1;
}

// Prescribes v, w of the listed ids for the next step and clears their pending forces.
struct Drive {
  std::vector<std::tuple<Id, Vec3, Vec3>> set;   // id, v, w
  void apply(Simulation& s) const {
    for (const auto& [id, v, w] : set) {
      const Index i = idx(s, id);
      s.particles.v[i] = v;
      s.particles.w[i] = w;
      s.particles.f[i].setZero();
      s.particles.t[i].setZero();
    }
  }
};

inline void run_driven(Simulation& s, const Drive& d, long long steps) {
  d.apply(s);
  for (long long k = 0; k < steps; ++k) {
    s.step();
    if (k + 1 < steps) d.apply(s);
  }
}

// Lattice block of bonded spheres (ids 1..), equal radii, touching, jittered positions.
inline void lattice(Simulation& s, int nx, int ny, int nz, double r, int mat, unsigned seed, double jitter,
             double vmax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Id id = 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        Vec3 x(2 * r * i, 2 * r * j, 2 * r * k + r);
        x += jitter * r * Vec3(u(rng), u(rng), u(rng));
        const Vec3 v = vmax * Vec3(u(rng), u(rng), u(rng));
        s.particles.add(id++, r * (1 + 0.05 * u(rng)), s.materials.material(mat).density, mat, x, v);
      }
}

}  // namespace bond_fixtures
