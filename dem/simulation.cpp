#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "dem/contact_law.hpp"

namespace dem {

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::Integrate: return "integrate";
    case Stage::Neighbor: return "neighbor";
    case Stage::Pair: return "pair";
    case Stage::Wall: return "wall";
    case Stage::External: return "external";
    case Stage::Kick: return "kick";
    case Stage::Count: break;
  }
  return "?";
}

double StageTimers::total() const { return std::accumulate(seconds.begin(), seconds.end(), 0.0); }

namespace {
using Clock = std::chrono::steady_clock;
struct StageTimer {
  StageTimers& t;
  Stage s;
  Clock::time_point t0 = Clock::now();
  ~StageTimer() { t.seconds[static_cast<int>(s)] += std::chrono::duration<double>(Clock::now() - t0).count(); }
};
[[noreturn]] void fail(const std::string& m) { throw std::invalid_argument(m); }
}  // namespace

void Simulation::initialize() {
  prepare();
  rebuild(true);
  compute_forces();
}

void Simulation::prepare(bool strict_box) {
  const std::size_t n = particles.size();
  const int nm = materials.size();
  if (!(std::isfinite(params.dt) && params.dt > 0)) fail("simulation.dt must be a finite time step > 0 s");
  if (!params.gravity.allFinite()) fail("simulation.gravity must be finite");
  if (params.threads < 1) fail("simulation.threads must be >= 1");
  if (!(params.time_step_fraction > 0 && params.time_step_fraction <= 1))
    fail("simulation.time_step_fraction must be in (0, 1]");
  std::vector<bool> used(static_cast<std::size_t>(nm) * nm, false);
  std::vector<bool> pmat(nm, false);
  for (std::size_t i = 0; i < n; ++i) {
    const int m = particles.material[i];
    if (m < 0 || m >= nm) fail("particle " + std::to_string(particles.id[i]) + ": unknown material index");
    if (!(std::isfinite(particles.radius[i]) && particles.radius[i] > 0))
      fail("particle " + std::to_string(particles.id[i]) + ": radius must be finite and > 0 m");
    if (!particles.x[i].allFinite() || !particles.v[i].allFinite() || !particles.w[i].allFinite())
      fail("particle " + std::to_string(particles.id[i]) + ": position and velocities must be finite");
    pmat[m] = true;
  }
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b)
      if (pmat[a] && pmat[b]) used[a * nm + b] = used[b * nm + a] = true;
  for (const auto& w : walls) {
    if (w.material < 0 || w.material >= nm) fail("wall '" + w.name + "': unknown material");
    if (!w.velocity.allFinite()) fail("wall '" + w.name + "': velocity must be finite");
    if (w.type == WallType::Cylinder && !(w.radius > 0 && w.height > 0))
      fail("wall '" + w.name + "': cylinder radius and height must be > 0 m");
    for (int a = 0; a < nm; ++a)
      if (pmat[a]) used[a * nm + w.material] = used[w.material * nm + a] = true;
  }
  materials.check_complete(used);

  double rmax = 0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  skin_ = params.skin > 0 ? params.skin : 0.4 * rmax;
  if (!(std::isfinite(skin_) && skin_ > 0)) skin_ = 1e-3;
  margin_ = 0;
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b) {
      const ContactLaw& L = materials.law(a, b);
      if (used[a * nm + b] && L.jkr)
        margin_ = std::max(margin_, terms::CohesionJkr::critical_overlap(rmax, L.gamma, L.E_star));
    }
  check_periodic(rmax, strict_box);
  need_roll_ = materials.any_rolling(RollingModel::ElasticPlastic);
  need_flags_ = materials.any_jkr();

  check_time_step();
  omp_set_num_threads(params.threads);
  fbuf_.assign(params.threads, {});
  tbuf_.assign(params.threads, {});
  wall_force_.assign(walls.size(), Vec3::Zero());
  wall_shift_.assign(walls.size(), Vec3::Zero());
  if (wall_lists_.size() != walls.size()) wall_lists_.assign(walls.size(), {});
  initialized_ = true;
}

void Simulation::check_periodic(double rmax, bool strict_box) const {
  const PeriodicBox& B = params.periodic;
  if (!B.any()) return;
  const char* names[3] = {"x", "y", "z"};
  const double need = 2 * (2 * rmax + margin_ + skin_);
  for (int k = 0; k < 3; ++k) {
    if (!B.axis[k]) continue;
    const std::string ax = names[k];
    if (!(std::isfinite(B.lo[k]) && std::isfinite(B.hi[k]) && B.hi[k] > B.lo[k]))
      fail("simulation.periodic: the " + ax + " bounds must be finite with lo < hi");
    if (B.length(k) < need) {
      std::ostringstream os;
      os << "simulation.periodic: the " << ax << " period " << B.length(k)
         << " m is shorter than twice the largest cut-off plus the skin, 2 x (2 r_max + adhesion margin + skin) = " << need
         << " m (a particle would meet two images of another)";
      fail(os.str());
    }
  }
  // particles inside the box (a restored state may stand up to half the skin outside)
  const double tol = strict_box ? 0.0 : skin_;
  for (std::size_t i = 0; i < particles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (B.axis[k] && !(particles.x[i][k] >= B.lo[k] - tol && particles.x[i][k] < B.hi[k] + tol)) {
        std::ostringstream os;
        os << "particle " << particles.id[i] << " at " << names[k] << " = " << particles.x[i][k]
           << " m lies outside the periodic box [" << B.lo[k] << ", " << B.hi[k] << ") m";
        fail(os.str());
      }
  // walls must look the same from every image
  for (const auto& w : walls)
    for (int k = 0; k < 3; ++k) {
      if (!B.axis[k]) continue;
      const Vec3 e = Vec3::Unit(k);
      const bool plane_ok = w.type != WallType::Plane || std::abs(w.normal.normalized().dot(e)) < 1e-12;
      const bool cyl_ok = w.type != WallType::Cylinder ||
                          (std::abs(w.axis.normalized().dot(e)) > 1 - 1e-12 && w.height >= B.length(k));
      if (!plane_ok || !cyl_ok || std::abs(w.velocity.dot(e)) > 0)
        fail("wall '" + w.name + "' is not invariant along the periodic " + names[k] +
             " axis (a plane must be parallel to it, a cylinder's axis along it over the whole period, and it must not "
             "move along it)");
    }
}

TimeStepReport Simulation::time_step_report_at(double dt) const {
  TimeStepReport rep = compute_time_step_report(particles, materials, walls, dt, params.max_impact_velocity, bond_scope_);
  rep.dt_set_by = params.dt_set_by;
  return rep;
}

void Simulation::check_time_step() {
  const std::size_t n = particles.size();
  ts_report_ = time_step_report_at(params.dt);
  if (n > 0 && params.dt > params.time_step_fraction * ts_report_.stable) {
    std::ostringstream os;
    os << "time step too large: dt = " << params.dt << " s exceeds " << params.time_step_fraction
       << " x the stable step " << ts_report_.stable << " s (limited by " << ts_report_.limiting
       << "; Rayleigh step " << ts_report_.rayleigh << " s)";
    if (!params.force_time_step) fail(os.str() + "; reduce simulation.dt or set simulation.force_time_step = true");
    std::fprintf(stderr, "warning: %s (forced)\n", os.str().c_str());
  }
}

void Simulation::recheck_time_step() {
  if (initialized_) check_time_step();
}

void Simulation::move_walls() {
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Vec3 d = walls[k].current_velocity(time) * params.dt;
    if (d.squaredNorm() > 0) {
      walls[k].translate(d);
      wall_shift_[k] += d;
    }
  }
}

void Simulation::step() {
  if (!initialized_) initialize();
  const double dt = params.dt, half = 0.5 * dt;
  const std::size_t n = particles.size();
  double maxd2 = 0;
  {
    StageTimer st{timers, Stage::Integrate};
    Vec3* x = particles.x.data();
    Vec3* v = particles.v.data();
    Vec3* w = particles.w.data();
    const Vec3* f = particles.f.data();
    const Vec3* t = particles.t.data();
    const double* m = particles.mass.data();
    const double* I = particles.inertia.data();
    if (x_build_.size() != n) {   // particles added or removed by the caller
      x_build_.assign(n, Vec3::Zero());
      dirty_ = true;
    }
    const Vec3* xb = x_build_.data();
#pragma omp parallel for schedule(static) reduction(max : maxd2) num_threads(nt())
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (half / m[i]) * f[i];
      x[i] += dt * v[i];
      w[i] += (half / I[i]) * t[i];
      maxd2 = std::max(maxd2, (x[i] - xb[i]).squaredNorm());
    }
    move_walls();
    time += dt;
  }
  {
    StageTimer st{timers, Stage::Neighbor};
    bool need = dirty_ || std::sqrt(maxd2) > 0.5 * skin_;
    for (const auto& s : wall_shift_) need = need || s.norm() > 0.5 * skin_;
    if (need) rebuild(true);
  }
  compute_forces();
  {
    StageTimer st{timers, Stage::Kick};
    Vec3* v = particles.v.data();
    Vec3* w = particles.w.data();
    const Vec3* f = particles.f.data();
    const Vec3* t = particles.t.data();
    const double* m = particles.mass.data();
    const double* I = particles.inertia.data();
#pragma omp parallel for schedule(static) num_threads(nt())
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (half / m[i]) * f[i];
      w[i] += (half / I[i]) * t[i];
    }
  }
  ++step_count;
}

void Simulation::run(long long steps, const std::function<void(const Simulation&)>& every_step) {
  for (long long s = 0; s < steps; ++s) {
    step();
    if (every_step) every_step(*this);
  }
}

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

  // 2. carry the history of touching pairs: (partner, old slot) bucketed by the lower new index;
  //    two counting passes, 8 bytes per carried contact, the springs are copied from the old arrays
  struct Carry {
    Index hi;
    std::uint32_t old_k;
    bool flip;   // the pair's first particle is now the second
  };
  std::vector<std::uint32_t> cstart(n + 1, 0);
  std::vector<Carry> carry;
  const std::size_t old_n = nl_.offset.empty() ? 0 : nl_.offset.size() - 1;
  auto has_history = [&](std::uint32_t k) { return touching_[k] || (need_flags_ && flags_[k]); };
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
  // the old list's springs, kept until copied; a spring is stored from its first particle's side,
  // so it is negated when the pair's order flips
  std::vector<Vec3> old_shear, old_roll;
  std::vector<unsigned char> old_flags;
  std::vector<float> old_jkr;
  old_shear.swap(shear_);
  old_roll.swap(roll_);
  old_flags.swap(flags_);
  old_jkr.swap(jkr_s_);

  // 3. new list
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
  const std::size_t np = nl_.pairs();
  shear_.assign(np, Vec3::Zero());
  touching_.assign(np, 0);
  if (need_roll_) roll_.assign(np, Vec3::Zero()); else roll_.clear();
  if (need_flags_) flags_.assign(np, 0); else flags_.clear();
  if (need_flags_) jkr_s_.assign(np, 0.0f); else jkr_s_.clear();
#pragma omp parallel for schedule(static) num_threads(nt())
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t cb = cstart[i], ce = cstart[i + 1];
    if (cb == ce) continue;
    for (std::uint32_t k = nl_.offset[i]; k < nl_.offset[i + 1]; ++k) {
      const Index j = nl_.nbr[k];
      for (std::uint32_t c = cb; c < ce; ++c)
        if (carry[c].hi == j) {
          const std::uint32_t ok = carry[c].old_k;
          const double sign = carry[c].flip ? -1.0 : 1.0;
          shear_[k] = sign * old_shear[ok];
          touching_[k] = 1;
          if (need_roll_) roll_[k] = sign * old_roll[ok];
          if (need_flags_) {
            flags_[k] = old_flags[ok];
            jkr_s_[k] = old_jkr[ok];
          }
          break;
        }
    }
  }

  // 4. wall lists, history carried by particle index
  for (std::size_t wi = 0; wi < walls.size(); ++wi) {
    WallContactList& L = wall_lists_[wi];
    std::vector<int> slot(n, -1);
    for (std::size_t k = 0; k < L.particle.size(); ++k)
      if (L.shear[k].squaredNorm() > 0 || (need_flags_ && L.flags[k]) || (need_roll_ && L.roll[k].squaredNorm() > 0))
        if (remap(L.particle[k]) >= 0) slot[remap(L.particle[k])] = static_cast<int>(k);
    WallContactList M;
    const Wall& w = walls[wi];
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 nrm;
      double dist;
      if (!w.closest(particles.x[i], nrm, dist)) continue;
      if (dist >= particles.radius[i] + skin_ + margin_) continue;
      if (w.type == WallType::Plane && dist < -particles.radius[i]) continue;   // far behind the plane
      M.particle.push_back(static_cast<Index>(i));
      const int s = slot[i];
      M.shear.push_back(s >= 0 ? L.shear[s] : Vec3::Zero());
      M.roll.push_back(s >= 0 && need_roll_ ? L.roll[s] : Vec3::Zero());
      M.flags.push_back(s >= 0 && need_flags_ ? L.flags[s] : 0);
    }
    L = std::move(M);
    wall_shift_[wi].setZero();
  }
  x_build_ = particles.x;
  id_build_ = particles.id;
  dirty_ = false;
  ++rebuilds;
  for (auto& l : listeners_) l(*this, new_of_old);
}

void Simulation::compute_forces() {
  const std::size_t n = particles.size();
  const int nt = this->nt();
  contacts_ = wall_contacts_ = 0;
  if (nt == 1) {
    {
      StageTimer st{timers, Stage::Pair};
      const Vec3 g = params.gravity;
      for (std::size_t i = 0; i < n; ++i) {
        particles.f[i] = particles.mass[i] * g;
        particles.t[i].setZero();
      }
      contacts_ = pair_range(0, n, particles.f.data(), particles.t.data());
    }
    {
      StageTimer st{timers, Stage::Wall};
      for (std::size_t wi = 0; wi < walls.size(); ++wi) {
        Vec3 acc = Vec3::Zero();
        wall_contacts_ += wall_range(wi, 0, wall_lists_[wi].particle.size(), particles.f.data(), particles.t.data(), acc);
        wall_force_[wi] = acc;
      }
    }
  } else {
    // One parallel region with a single barrier: every thread adds its pair and wall contacts
    // into its own buffers, then the buffers are summed in thread order (deterministic for a
    // fixed thread count). Few synchronisation points matter on a shared, noisy machine.
    for (int t = 0; t < nt; ++t) {
      fbuf_[t].resize(n);
      tbuf_[t].resize(n);
    }
    const std::size_t nw = walls.size();
    std::vector<Vec3> wacc(static_cast<std::size_t>(nt) * nw, Vec3::Zero());
    std::size_t contacts = 0, wcontacts = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double t_pair = 0;
#pragma omp parallel num_threads(nt) reduction(+ : contacts, wcontacts)
    {
      const int tid = omp_get_thread_num();
      Vec3* F = fbuf_[tid].data();
      Vec3* T = tbuf_[tid].data();
      std::fill(fbuf_[tid].begin(), fbuf_[tid].end(), Vec3::Zero());
      std::fill(tbuf_[tid].begin(), tbuf_[tid].end(), Vec3::Zero());
      {
        // split by neighbour-list entries (equal pair counts per thread, not equal particles:
        // particles near the free surface and the walls have shorter lists)
        const std::uint32_t* off = nl_.offset.data();
        const std::uint64_t total = off[n];
        auto split = [&](int t) -> std::size_t {
          if (t == 0) return 0;
          if (t == nt) return n;
          const std::uint64_t want = total * static_cast<std::uint64_t>(t) / static_cast<std::uint64_t>(nt);
          return static_cast<std::size_t>(std::lower_bound(off, off + n, want) - off);
        };
        contacts += pair_range(split(tid), split(tid + 1), F, T);
      }
      if (tid == 0) t_pair = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (std::size_t wi = 0; wi < nw; ++wi) {
        const std::size_t m = wall_lists_[wi].particle.size();
        wcontacts += wall_range(wi, m * tid / nt, m * (tid + 1) / nt, F, T, wacc[tid * nw + wi]);
      }
#pragma omp barrier
      const Vec3 g = params.gravity;
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        Vec3 f = particles.mass[i] * g, t = Vec3::Zero();
        for (int b = 0; b < nt; ++b) {
          f += fbuf_[b][i];
          t += tbuf_[b][i];
        }
        particles.f[i] = f;
        particles.t[i] = t;
      }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timers.seconds[static_cast<int>(Stage::Pair)] += t_pair;
    timers.seconds[static_cast<int>(Stage::Wall)] += total - t_pair;
    for (std::size_t wi = 0; wi < nw; ++wi) {
      Vec3 sum = Vec3::Zero();
      for (int t = 0; t < nt; ++t) sum += wacc[t * nw + wi];
      wall_force_[wi] = sum;
    }
    contacts_ = contacts;
    wall_contacts_ = wcontacts;
  }
  {
    StageTimer st{timers, Stage::External};
    for (auto& p : providers_) p(*this);
  }
}

std::size_t Simulation::pair_range(std::size_t i0, std::size_t i1, Vec3* F, Vec3* T) {
  const Vec3* x = particles.x.data();
  const Vec3* v = particles.v.data();
  const Vec3* w = particles.w.data();
  const double* rad = particles.radius.data();
  const double* mass = particles.mass.data();
  const double* inert = particles.inertia.data();
  const int* mat = particles.material.data();
  const double dt = params.dt;
  const double margin = margin_;
  const PeriodicBox& box = params.periodic;
  const bool periodic = box.any();
  std::size_t contacts = 0;
  for (std::size_t i = i0; i < i1; ++i) {
    const std::uint32_t kb = nl_.offset[i], ke = nl_.offset[i + 1];
    if (kb == ke) continue;
    const Vec3 xi = x[i], vi = v[i], wi = w[i];
    const double ri = rad[i], mi = mass[i];
    const ContactLaw* Li = &materials.law(mat[i], 0);
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (std::uint32_t k = kb; k < ke; ++k) {
      const Index j = nl_.nbr[k];
      const Vec3 d = periodic ? box.min_image(xi - x[j]) : Vec3(xi - x[j]);
      const double d2 = d.squaredNorm();
      const double rsum = ri + rad[j];
      const ContactLaw& L = Li[mat[j]];
      const double reach = L.jkr ? rsum + margin : rsum;
      if (d2 >= reach * reach) {
        if (touching_[k]) {
          shear_[k].setZero();
          if (need_roll_) roll_[k].setZero();
          touching_[k] = 0;
        }
        if (need_flags_) {
          flags_[k] = 0;
          jkr_s_[k] = 0;
        }
        continue;
      }
      ContactGeometry g;
      const double dist = std::sqrt(d2);
      g.n = d * (1.0 / dist);
      g.delta = rsum - dist;
      const double rj = rad[j], mj = mass[j];
      g.R = ri * rj / rsum;
      g.m = mi * mj / (mi + mj);
      g.li = ri - 0.5 * g.delta;
      g.lj = rj - 0.5 * g.delta;
      const Vec3 vrel = vi - v[j] - (g.li * wi + g.lj * w[j]).cross(g.n);
      g.vn = vrel.dot(g.n);
      g.vt = vrel - g.vn * g.n;
      g.dt = dt;
      if (L.rolling != RollingModel::None) {
        Vec3 wr = wi - w[j];
        g.w_roll = wr - wr.dot(g.n) * g.n;
        const double Ii = inert[i] + mi * g.li * g.li, Ij = inert[j] + mj * g.lj * g.lj;
        g.I_roll = Ii * Ij / (Ii + Ij);    // 1 / (1/Ii + 1/Ij) with one division
      } else {
        g.w_roll.setZero();
        g.I_roll = 0;
      }
      ContactHistory h{&shear_[k], need_roll_ ? &roll_[k] : nullptr, need_flags_ ? &flags_[k] : nullptr,
                       need_flags_ ? &jkr_s_[k] : nullptr};
      ContactOutput out;
      evaluate_contact(g, L, h, out);
      touching_[k] = out.touching;
      if (!out.touching) continue;
      ++contacts;
      fi += out.force;
      ti += out.torque_i;
      F[j] -= out.force;
      T[j] += out.torque_j;
    }
    F[i] += fi;
    T[i] += ti;
  }
  return contacts;
}

std::size_t Simulation::wall_range(std::size_t wi, std::size_t k0, std::size_t k1, Vec3* F, Vec3* T, Vec3& acc) {
  const Wall& wall = walls[wi];
  WallContactList& L = wall_lists_[wi];
  const Vec3 vw = wall.current_velocity(time);
  std::size_t cnt = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    const Index i = L.particle[k];
    const Vec3 xi = particles.x[i];
    ContactGeometry g;
    double dist;
    if (!wall.closest(xi, g.n, dist)) continue;
    const double ri = particles.radius[i];
    const ContactLaw& law = materials.law(particles.material[i], wall.material);
    g.delta = ri - dist;
    if (g.delta < -(law.jkr ? margin_ : 0.0) || (wall.type == WallType::Plane && dist < -ri)) {
      L.shear[k].setZero();
      L.roll[k].setZero();
      L.flags[k] = 0;
      continue;
    }
    g.R = ri;
    g.m = particles.mass[i];
    g.li = dist;
    g.lj = 0;
    const Vec3 wi = particles.w[i];
    const Vec3 vrel = particles.v[i] - vw - g.li * wi.cross(g.n);
    g.vn = vrel.dot(g.n);
    g.vt = vrel - g.vn * g.n;
    g.dt = params.dt;
    g.w_roll = wi - wi.dot(g.n) * g.n;
    g.I_roll = particles.inertia[i] + g.m * g.li * g.li;
    ContactHistory h{&L.shear[k], &L.roll[k], &L.flags[k]};
    ContactOutput out;
    evaluate_contact(g, law, h, out);
    if (!out.touching) continue;
    ++cnt;
    F[i] += out.force;
    T[i] += out.torque_i;
    acc -= out.force;
  }
  return cnt;
}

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

double Simulation::kinetic_energy() const {
  double e = 0;
  for (std::size_t i = 0; i < particles.size(); ++i)
    e += 0.5 * particles.mass[i] * particles.v[i].squaredNorm() + 0.5 * particles.inertia[i] * particles.w[i].squaredNorm();
  return e;
}

double Simulation::max_speed() const {
  double m = 0;
  for (const auto& v : particles.v) m = std::max(m, v.squaredNorm());
  return std::sqrt(m);
}

std::size_t Simulation::contact_count() const { return contacts_; }
std::size_t Simulation::wall_contact_count() const { return wall_contacts_; }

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
