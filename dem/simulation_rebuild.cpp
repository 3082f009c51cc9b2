// The neighbour stage of dem::Simulation: the new half list (grid or all-pairs), the Morton
// re-sort, and the history records carried over to the new pair list and wall lists by particle
// id (whole records: HistoryMap, never a slot by name).
#include <omp.h>

#include <algorithm>

#include "dem/simulation.hpp"
#include "dem/simulation_stages.hpp"

namespace dem {

void Simulation::rebuild(bool allow_sort) {
  const std::size_t n = particles.size();
  // 0. particles added, removed or reordered by the caller since the last build: map the old
  //    build's indices to the current ones by id (-1: gone)
  std::vector<Index> cur_of_old;
  const bool changed = !id_build_.empty() &&
                       (id_build_.size() != n || !std::equal(id_build_.begin(), id_build_.end(), particles.id.begin()));
  if (changed) {
    std::vector<std::pair<Id, Index>> by_id(n);
    for (std::size_t i = 0; i < n; ++i) by_id[i] = {particles.id[i], static_cast<Index>(i)};
    std::sort(by_id.begin(), by_id.end());
    cur_of_old.assign(id_build_.size(), -1);
    for (std::size_t k = 0; k < id_build_.size(); ++k) {
      auto it = std::lower_bound(by_id.begin(), by_id.end(), std::pair<Id, Index>{id_build_[k], -1});
      if (it != by_id.end() && it->first == id_build_[k]) cur_of_old[k] = it->second;
    }
  }
  // 0b. periodic axes: positions back into the box (the pair loop takes the nearest image)
  if (params.periodic.any())
    for (auto& xi : particles.x) xi = params.periodic.wrap(xi);
  // 1. optional re-sort along a Morton curve; new_of_old maps old-build indices to new ones
  std::vector<Index> new_of_old;
  double rmax = 0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  const bool sort = allow_sort && params.sort_every_rebuilds > 0 && rebuilds % params.sort_every_rebuilds == 0 && n > 1;
  std::vector<Index> new_of_cur;
  if (sort) {
    std::vector<Index> order = morton_order(particles.x, 2 * rmax + skin_);
    bool identity = true;
    for (std::size_t k = 0; k < n && identity; ++k) identity = order[k] == static_cast<Index>(k);
    if (!identity) {
      particles.permute(order);
      new_of_cur.assign(n, 0);
      for (std::size_t k = 0; k < n; ++k) new_of_cur[order[k]] = static_cast<Index>(k);
    }
  }
  if (changed) {
    new_of_old = cur_of_old;
    if (!new_of_cur.empty())
      for (auto& v : new_of_old)
        if (v >= 0) v = new_of_cur[v];
  } else {
    new_of_old = std::move(new_of_cur);
  }
  auto remap = [&](Index i) { return new_of_old.empty() ? i : new_of_old[i]; };

  // 2. carry the history of the pairs with a record in use: (partner, old entry) bucketed by the
  //    lower new index; two counting passes, 8 bytes per carried contact, the records are copied
  //    from the old store
  struct Carry {
    Index hi;
    std::uint32_t old_k;
    bool flip;   // the pair's first particle is now the second
  };
  std::vector<std::uint32_t> cstart(n + 1, 0);
  std::vector<Carry> carry;
  const std::size_t old_n = nl_.offset.empty() ? 0 : nl_.offset.size() - 1;
  const HistoryLayout& old_layout = pairs_.layout();
  auto has_history = [&](std::uint32_t k) { return touching_[k] || !old_layout.empty(pairs_[k]); };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t i = 0; i < n; ++i) cstart[i + 1] += cstart[i];
      carry.resize(cstart[n]);
      fill.assign(cstart.begin(), cstart.end() - 1);
    }
    for (std::size_t i = 0; i < old_n; ++i)
      for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
        if (!has_history(k)) continue;
        const Index a = remap(static_cast<Index>(i)), b = remap(nl_.nbr[k]);
        if (a < 0 || b < 0) continue;   // a partner was removed
        const Index lo = std::min(a, b), hi = std::max(a, b);
        if (pass == 0) ++cstart[lo + 1];
        else carry[fill[lo]++] = Carry{hi, k, a > b};
      }
  }
  // the old records, kept until copied; a record is seen from its pair's first particle, so its
  // negate_on_swap slots are negated when the pair's order flips
  HistoryStore old(pair_layout_);
  old.swap(pairs_);

  // 3. new list, its records zero, the carried ones copied in
  build_pair_list();
  const std::size_t np = nl_.pairs();
  pairs_.assign(np);
  touching_.assign(np, 0);
  const HistoryMap map(old.layout(), pairs_.layout());
#pragma omp parallel for schedule(static) num_threads(nt())
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t cb = cstart[i], ce = cstart[i + 1];
    if (cb == ce) continue;
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      const Index j = nl_.nbr[k];
      for (std::uint32_t c = cb; c < ce; ++c)
        if (carry[c].hi == j) {
          map.copy(old[carry[c].old_k], pairs_[k], carry[c].flip);
          touching_[k] = 1;
          break;
        }
    }
  }

  // 4. wall lists, history carried by particle index
  rebuild_wall_lists(new_of_old);
  x_build_ = particles.x;
  id_build_ = particles.id;
  dirty_ = false;
  ++rebuilds;
  for (auto& l : listeners_) l(*this, new_of_old);
}

void Simulation::build_pair_list() {
  const std::size_t n = particles.size();
  if (brute_force_neighbors) {
    nl_.offset.assign(n + 1, 0);
    nl_.nbr.clear();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const double cut = particles.radius[i] + particles.radius[j] + skin_ + margin_;
        if (params.periodic.min_image(particles.x[i] - particles.x[j]).squaredNorm() < cut * cut)
          nl_.nbr.push_back(static_cast<Index>(j));
      }
      nl_.offset[i + 1] = static_cast<std::uint32_t>(nl_.nbr.size());
    }
  } else {
    build_half_list(particles, skin_, margin_, nl_, grid_, nt(), &params.periodic);
  }
}

void Simulation::rebuild_wall_lists(const std::vector<Index>& new_of_old) {
  const std::size_t n = particles.size();
  auto remap = [&](Index i) { return new_of_old.empty() ? i : new_of_old[i]; };
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    WallContactList& L = wall_lists_[wi];
    std::vector<int> slot(n, -1);
    for (std::size_t k = 0; k < L.particle.size(); ++k)
      if (!L.history.layout().empty(L.history[k]))
        if (remap(L.particle[k]) >= 0) slot[remap(L.particle[k])] = static_cast<int>(k);
    WallContactList M;
    M.history = HistoryStore(wall_layout_);
    const HistoryMap map(L.history.layout(), wall_layout_);
    const Wall& w = walls[wi];
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 nrm;
      double dist;
      if (!w.closest(particles.x[i], nrm, dist)) continue;
      if (dist >= particles.radius[i] + skin_ + margin_) continue;
      if (w.type == WallType::Plane && dist < -particles.radius[i]) continue;   // far behind the plane
      M.particle.push_back(static_cast<Index>(i));
      std::byte* r = M.history.append();
      if (slot[i] >= 0) map.copy(L.history[slot[i]], r, false);
    }
    L = std::move(M);
    wall_shift_[wi].setZero();
  }
}

}  // namespace dem
