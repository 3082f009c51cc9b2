#include "lab/grip.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lab {

using dem::Vec3;

std::shared_ptr<ParticleGrips> ParticleGrips::attach(dem::Simulation& sim) {
  std::shared_ptr<ParticleGrips> g(new ParticleGrips(sim));
  sim.add_force_provider([g](dem::Simulation& s) { g->provide(s); });
  sim.add_rebuild_listener([g](dem::Simulation&, const std::vector<dem::Index>&) { g->dirty_ = true; });
  return g;
}

int ParticleGrips::add(std::vector<dem::Id> ids, const Vec3& velocity) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (const Grip& other : grips_)
    for (dem::Id id : ids)
      if (std::binary_search(other.ids.begin(), other.ids.end(), id))
        throw std::invalid_argument("lab grips: particle id " + std::to_string(id) + " is in two grips");
  std::vector<dem::Id> present(sim_.particles.id.begin(), sim_.particles.id.end());
  std::sort(present.begin(), present.end());
  for (dem::Id id : ids)
    if (!std::binary_search(present.begin(), present.end(), id))
      throw std::invalid_argument("lab grips: no particle with id " + std::to_string(id));
  grips_.push_back({std::move(ids), velocity, Vec3::Zero()});
  resolve();
  for (std::size_t i = 0; i < flag_.size(); ++i)
    if (flag_[i] == static_cast<int>(grips_.size()) - 1) hold(i, velocity);
  return static_cast<int>(grips_.size()) - 1;
}

void ParticleGrips::resolve() {
  const auto& P = sim_.particles;
  flag_.assign(P.size(), -1);
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t g = 0; g < grips_.size(); ++g)
      if (std::binary_search(grips_[g].ids.begin(), grips_[g].ids.end(), P.id[i])) {
        flag_[i] = static_cast<int>(g);
        break;
      }
  dirty_ = false;
}

void ParticleGrips::hold(std::size_t i, const Vec3& v) {
  auto& P = sim_.particles;
  P.v[i] = v;
  P.w[i].setZero();
  P.f[i].setZero();
  P.t[i].setZero();
}

void ParticleGrips::provide(dem::Simulation& s) {
  if (dirty_ || flag_.size() != s.particles.size()) resolve();
  for (Grip& g : grips_) g.load.setZero();
  const Vec3 gravity = s.params.gravity;
  auto& P = s.particles;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const int g = flag_[i];
    if (g < 0) continue;
    grips_[g].load += P.f[i] - P.mass[i] * gravity;
    hold(i, grips_[g].velocity);
  }
}

}  // namespace lab
