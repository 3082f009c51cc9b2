#pragma once
// Grips: groups of particles whose translational velocity is prescribed and whose rotation is
// held (the clamps of a tension test). The simulator has no fixed-particle flag; a grip is a force
// provider (Simulation::add_force_provider), so dem/ is untouched.
//
// How it holds a particle exactly: the provider runs in the External stage, after the pair, wall
// and earlier providers' (bonds') forces are in particles.f. For each gripped particle it records
// the load f - m g (what the rest of the system exerts on it: contacts, bonds, walls; its own
// weight is the grip's, as a load cell zeroed with its clamp mounted), then sets v = the grip's
// velocity, w = 0 and f = t = 0. The second half kick and the next step's first half kick then add
// nothing, so the drift moves the particle by exactly v dt: the prescribed motion, with the
// reaction = -load. add() applies the same to the particles at once (no stale force is kicked in).
//
// Register the grips after any dem::BondModel of the simulation (providers run in registration
// order; the load must include the bond forces). Particles are found by id after every neighbour
// rebuild (re-sorts) and whenever the particle count changes.
#include <cstddef>
#include <memory>
#include <vector>

#include "dem/simulation.hpp"

namespace lab {

class ParticleGrips {
 public:
  // Registers the provider and a rebuild listener on sim; the returned object may be dropped and
  // kept alike (the callbacks share it). sim must outlive every use of it.
  static std::shared_ptr<ParticleGrips> attach(dem::Simulation& sim);

  // A new grip of the given particles (ids present in sim) moving at `velocity`; returns its index.
  int add(std::vector<dem::Id> ids, const dem::Vec3& velocity);
  void set_velocity(int grip, const dem::Vec3& v) { grips_.at(grip).velocity = v; }
  const dem::Vec3& velocity(int grip) const { return grips_.at(grip).velocity; }
  // Sum over the grip's particles of f - m g at the last step (N): the force the specimen exerts
  // on the grip.
  const dem::Vec3& load(int grip) const { return grips_.at(grip).load; }
  std::size_t size(int grip) const { return grips_.at(grip).ids.size(); }
  // Whether the particle at index i (current order) is gripped.
  bool gripped(std::size_t i) const { return i < flag_.size() && flag_[i] >= 0; }

 private:
  explicit ParticleGrips(dem::Simulation& sim) : sim_(sim) {}
  void provide(dem::Simulation& s);
  void resolve();   // flag_ from the ids
  void hold(std::size_t i, const dem::Vec3& v);
  struct Grip {
    std::vector<dem::Id> ids;   // sorted
    dem::Vec3 velocity = dem::Vec3::Zero();
    dem::Vec3 load = dem::Vec3::Zero();
  };
  dem::Simulation& sim_;
  std::vector<Grip> grips_;
  std::vector<int> flag_;   // grip of each particle index, -1 none
  bool dirty_ = true;
};

}  // namespace lab
