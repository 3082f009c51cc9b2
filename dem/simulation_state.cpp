// dem::Simulation's state: capture / restore (checkpoints) and the saved contacts by particle id.
#include <algorithm>
#include <string>

#include "dem/simulation.hpp"
#include "dem/simulation_stages.hpp"

namespace dem {

using detail::fail;

Simulation::State Simulation::capture() const {
  State s;
  s.time = time;
  s.step_count = step_count;
  s.rebuilds = rebuilds;
  s.particles = particles;
  s.x_build = x_build_;
  for (const auto& w : walls) {
    s.wall_point.push_back(w.point);
    s.wall_base.push_back(w.base);
  }
  s.wall_shift = wall_shift_;
  s.contacts = save_contacts();
  return s;
}

void Simulation::restore(State s) {
  if (s.wall_point.size() != walls.size() || s.wall_shift.size() != walls.size())
    fail("checkpoint has " + std::to_string(s.wall_point.size()) + " walls, the case " + std::to_string(walls.size()));
  if (s.x_build.size() != s.particles.size()) fail("checkpoint: inconsistent particle arrays");
  std::vector<Vec3> f_saved = std::move(s.particles.f), t_saved = std::move(s.particles.t);
  particles = std::move(s.particles);
  particles.f.assign(particles.size(), Vec3::Zero());
  particles.t.assign(particles.size(), Vec3::Zero());
  for (std::size_t k = 0; k < walls.size(); ++k) {
    walls[k].point = s.wall_point[k];
    walls[k].base = s.wall_base[k];
  }
  prepare(false);   // a restored state may stand up to half the skin outside a periodic box
  if (s.skin > 0) skin_ = s.skin;
  if (s.adhesion_margin >= 0) margin_ = s.adhesion_margin;
  // rebuild the list exactly as it was built: from the positions of the last build
  std::vector<Vec3> now = std::move(particles.x);
  particles.x = s.x_build;
  for (std::size_t k = 0; k < walls.size(); ++k) walls[k].translate(-s.wall_shift[k]);
  for (auto& L : wall_lists_) L = WallContactList{};
  nl_ = NeighborList{};
  id_build_.clear();
  rebuild(false);
  particles.x = std::move(now);
  for (std::size_t k = 0; k < walls.size(); ++k) walls[k].translate(s.wall_shift[k]);
  x_build_ = std::move(s.x_build);
  wall_shift_ = s.wall_shift;
  restore_contacts(s.contacts);
  particles.f = std::move(f_saved);
  particles.t = std::move(t_saved);
  time = s.time;
  step_count = s.step_count;
  rebuilds = s.rebuilds;
}

std::vector<Simulation::SavedContact> Simulation::save_contacts() const {
  std::vector<SavedContact> out;
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i + 1 < nl_.offset.size() && i < n; ++i)
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      const bool has = touching_[k] || (need_flags_ && flags_[k]);
      if (!has) continue;
      Id a = particles.id[i], b = particles.id[nl_.nbr[k]];
      const double sign = a > b ? -1.0 : 1.0;   // saved from the lower id's side
      if (a > b) std::swap(a, b);
      out.push_back({a, b, sign * shear_[k], need_roll_ ? Vec3(sign * roll_[k]) : Vec3::Zero(),
                     need_flags_ ? flags_[k] : (unsigned char)0, need_flags_ ? jkr_s_[k] : 0.0f});
    }
  for (std::size_t wi = 0; wi < wall_lists_.size(); ++wi) {
    const auto& L = wall_lists_[wi];
    for (std::size_t k = 0; k < L.particle.size(); ++k)
      if (L.shear[k].squaredNorm() > 0 || L.flags[k] || L.roll[k].squaredNorm() > 0)
        out.push_back({particles.id[L.particle[k]], -1 - static_cast<Id>(wi), L.shear[k], L.roll[k], L.flags[k], 0.0f});
  }
  std::sort(out.begin(), out.end(), [](const SavedContact& p, const SavedContact& q) {
    return p.a != q.a ? p.a < q.a : p.b < q.b;
  });
  return out;
}

void Simulation::restore_contacts(const std::vector<SavedContact>& c) {
  if (!initialized_) fail("restore_contacts: initialize() first");
  const std::size_t n = particles.size();
  std::vector<std::pair<Id, Index>> by_id(n);
  for (std::size_t i = 0; i < n; ++i) by_id[i] = {particles.id[i], static_cast<Index>(i)};
  std::sort(by_id.begin(), by_id.end());
  auto index_of = [&](Id id) -> Index {
    auto it = std::lower_bound(by_id.begin(), by_id.end(), std::pair<Id, Index>{id, -1});
    if (it == by_id.end() || it->first != id) fail("checkpoint contact refers to unknown particle id " + std::to_string(id));
    return it->second;
  };
  std::fill(shear_.begin(), shear_.end(), Vec3::Zero());
  std::fill(touching_.begin(), touching_.end(), 0);
  std::fill(roll_.begin(), roll_.end(), Vec3::Zero());
  std::fill(flags_.begin(), flags_.end(), 0);
  std::fill(jkr_s_.begin(), jkr_s_.end(), 0.0f);
  for (auto& L : wall_lists_) {
    std::fill(L.shear.begin(), L.shear.end(), Vec3::Zero());
    std::fill(L.roll.begin(), L.roll.end(), Vec3::Zero());
    std::fill(L.flags.begin(), L.flags.end(), 0);
  }
  for (const auto& s : c) {
    if (s.b < 0) {
      const std::size_t wi = static_cast<std::size_t>(-1 - s.b);
      if (wi >= wall_lists_.size()) fail("checkpoint contact refers to unknown wall");
      auto& L = wall_lists_[wi];
      const Index i = index_of(s.a);
      for (std::size_t k = 0; k < L.particle.size(); ++k)
        if (L.particle[k] == i) {
          L.shear[k] = s.shear;
          L.roll[k] = s.roll;
          L.flags[k] = s.flags;
        }
      continue;
    }
    Index i = index_of(s.a), j = index_of(s.b);
    const double sign = i > j ? -1.0 : 1.0;
    if (i > j) std::swap(i, j);
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k)
      if (nl_.nbr[k] == j) {
        shear_[k] = sign * s.shear;
        touching_[k] = 1;
        if (need_roll_) roll_[k] = sign * s.roll;
        if (need_flags_) {
          flags_[k] = s.flags;
          jkr_s_[k] = s.jkr_s;
        }
      }
  }
}

}  // namespace dem
