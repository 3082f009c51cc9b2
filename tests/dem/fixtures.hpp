#pragma once
// Small systems shared by the dem tests.
#include <random>

#include "dem/simulation.hpp"

namespace fixtures {

struct Mat {
  double E = 1e7, nu = 0.3, rho = 2500;
};

inline int add_mat(dem::Simulation& s, const std::string& name, Mat m = {}) {
  dem::Material mm;
  mm.name = name;
  mm.density = m.rho;
  mm.youngs_modulus = m.E;
  mm.poisson = m.nu;
  return s.materials.add_material(mm);
}

inline dem::InteractionParams frictionless(double e = 1.0) {
  dem::InteractionParams p;
  p.restitution = e;
  p.static_friction = 0;
  p.rolling_friction = 0;
  p.rolling_model = dem::RollingModel::None;
  return p;
}

// Two equal spheres on the x axis, centres at -/+ (r - delta/2), approaching at +-v/2.
inline void two_spheres(dem::Simulation& s, double r, double delta, double v, const dem::InteractionParams& p,
                        Mat m = {}) {
  int a = add_mat(s, "a", m);
  s.materials.set_interaction(a, a, p);
  s.particles.add(1, r, m.rho, a, dem::Vec3(-(r - delta / 2), 0, 0), dem::Vec3(v / 2, 0, 0));
  s.particles.add(2, r, m.rho, a, dem::Vec3(r - delta / 2, 0, 0), dem::Vec3(-v / 2, 0, 0));
  s.params.gravity.setZero();
}

// Random loose/dense cloud in a box, polydisperse radii.
inline void random_cloud(dem::Simulation& s, int n, double L, double r, double rstd, unsigned seed, int mat,
                         double vmax = 0.1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i) {
    double ri = r * (1 + rstd * (2 * u(rng) - 1));
    dem::Vec3 x(L * u(rng), L * u(rng), L * u(rng));
    dem::Vec3 v(vmax * (2 * u(rng) - 1), vmax * (2 * u(rng) - 1), vmax * (2 * u(rng) - 1));
    s.particles.add(i + 1, ri, s.materials.material(mat).density, mat, x, v);
  }
}

inline std::uint64_t hash_state(const dem::Simulation& s) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* p, std::size_t n) {
    const unsigned char* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) {
      h ^= c[k];
      h *= 1099511628211ULL;
    }
  };
  // by id, so that internal re-sorting does not matter
  std::vector<std::size_t> order(s.particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return s.particles.id[a] < s.particles.id[b]; });
  for (auto i : order) {
    mix(s.particles.x[i].data(), 24);
    mix(s.particles.v[i].data(), 24);
    mix(s.particles.w[i].data(), 24);
  }
  return h;
}

}  // namespace fixtures
