#pragma once
// The scene whose state files fuzz_checkpoint mutates, and that the regression test
// (tests/dem/test_checkpoint_fuzz_regressions.cpp) restores them into: one place for both.
#include "dem/simulation.hpp"
#include "dem/walls.hpp"

namespace fuzz_checkpoint_scene {

inline void setup(dem::Simulation& s) {
  dem::Material m;
  m.name = "a";
  m.density = 2500;
  m.youngs_modulus = 1e7;
  m.poisson = 0.3;
  const int a = s.materials.add_material(m);
  dem::InteractionParams p;
  p.restitution = 0.5;
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = dem::RollingModel::ElasticPlastic;
  p.surface_energy = 0.05;
  s.materials.set_interaction(a, a, p);
  for (auto& w : dem::make_box("box", dem::Vec3::Zero(), dem::Vec3(0.01, 0.01, 0.03), a)) s.walls.push_back(w);
  s.walls.back().velocity = dem::Vec3(0, 0, -0.05);
  s.params.dt = 2e-7;
  s.params.skin = 0.1e-3;
  s.params.threads = 1;
}

}  // namespace fuzz_checkpoint_scene
