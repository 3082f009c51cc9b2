// dem::Simulation's state: capture / restore (checkpoints) and the saved contacts by particle id,
// whose records carry their slots by name (dem/history.hpp).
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

Simulation::SavedContacts Simulation::save_contacts() const {
  // the contacts with a record in use, sorted by ids; a pair's record is saved from the lower id's
  // side (its negate_on_swap slots negated where that particle is the pair's second)
  struct Entry {
    Id a, b;
    std::size_t wall;   // walls.size() for a pair
    std::size_t k;      // entry of the pair list or the wall's list
    bool flip;
  };
  std::vector<Entry> e;
  const std::size_t n = particles.size();
  const HistoryLayout& pl = pairs_.layout();
  for (std::size_t i = 0; i + 1 < nl_.offset.size() && i < n; ++i)
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      if (!touching_[k] && pl.empty(pairs_[k])) continue;
      const Id a = particles.id[i], b = particles.id[nl_.nbr[k]];
      e.push_back({std::min(a, b), std::max(a, b), walls.size(), k, a > b});
    }
  for (std::size_t wi = 0; wi < wall_lists_.size(); ++wi) {
    const auto& L = wall_lists_[wi];
    for (std::size_t k = 0; k < L.particle.size(); ++k)
      if (!L.history.layout().empty(L.history[k]))
        e.push_back({particles.id[L.particle[k]], -1 - static_cast<Id>(wi), wi, k, false});
  }
  std::sort(e.begin(), e.end(), [](const Entry& p, const Entry& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; });
  SavedContacts out;
  out.records = HistoryStore(pl);
  out.records.reserve(e.size());
  out.ids.reserve(e.size());
  std::vector<HistoryMap> from_wall;
  for (const auto& L : wall_lists_) from_wall.emplace_back(L.history.layout(), pl);
  for (const Entry& c : e) {
    out.ids.push_back({c.a, c.b});
    std::byte* r = out.records.append();
    if (c.wall == walls.size()) pl.copy(pairs_[c.k], r, c.flip);
    else from_wall[c.wall].copy(wall_lists_[c.wall].history[c.k], r, false);
  }
  return out;
}

void Simulation::restore_contacts(const SavedContacts& c) {
  if (!initialized_) fail("restore_contacts: initialize() first");
  if (c.records.size() != c.ids.size()) fail("restore_contacts: " + std::to_string(c.ids.size()) + " contacts with " +
                                             std::to_string(c.records.size()) + " history records");
  const std::size_t n = particles.size();
  std::vector<std::pair<Id, Index>> by_id(n);
  for (std::size_t i = 0; i < n; ++i) by_id[i] = {particles.id[i], static_cast<Index>(i)};
  std::sort(by_id.begin(), by_id.end());
  auto index_of = [&](Id id) -> Index {
    auto it = std::lower_bound(by_id.begin(), by_id.end(), std::pair<Id, Index>{id, -1});
    if (it == by_id.end() || it->first != id) fail("checkpoint contact refers to unknown particle id " + std::to_string(id));
    return it->second;
  };
  // the saved records by slot name into the pair and wall layouts (refuses a slot it cannot place)
  const HistoryMap to_pair(c.records.layout(), pairs_.layout());
  std::vector<HistoryMap> to_wall;
  for (const auto& L : wall_lists_) to_wall.emplace_back(c.records.layout(), L.history.layout());
  pairs_.zero_all();
  std::fill(touching_.begin(), touching_.end(), 0);
  for (auto& L : wall_lists_) L.history.zero_all();
  for (std::size_t m = 0; m < c.size(); ++m) {
    const SavedContacts::Ids& s = c.ids[m];
    if (s.b < 0) {
      const std::size_t wi = static_cast<std::size_t>(-1 - s.b);
      if (wi >= wall_lists_.size()) fail("checkpoint contact refers to unknown wall");
      auto& L = wall_lists_[wi];
      const Index i = index_of(s.a);
      for (std::size_t k = 0; k < L.particle.size(); ++k)
        if (L.particle[k] == i) to_wall[wi].copy(c.records[m], L.history[k], false);
      continue;
    }
    Index i = index_of(s.a), j = index_of(s.b);
    const bool flip = i > j;
    if (i > j) std::swap(i, j);
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k)
      if (nl_.nbr[k] == j) {
        to_pair.copy(c.records[m], pairs_[k], flip);
        touching_[k] = 1;
      }
  }
}

}  // namespace dem
