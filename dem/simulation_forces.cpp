// The force stages of dem::Simulation: pair and wall contacts (one thread, or one parallel region
// with per-thread buffers), then the external force providers. Each contact's history is its
// record in the pair or wall store, read by the terms through ContactHistory.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/contact_law.hpp"
#include "dem/simulation.hpp"
#include "dem/simulation_stages.hpp"

namespace dem {

using detail::StageTimer;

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
  // the history store and its offsets, loaded once for the range
  const HistoryLayout& hl = pairs_.layout();
  std::byte* const hist = pairs_.data();
  const std::size_t stride = pairs_.stride();
  const HistoryOffsets hoff = hl.offsets();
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
        if (touching_[k]) {   // a record not in use is zero
          hl.zero(hist + k * stride);
          touching_[k] = 0;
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
      const ContactHistory h{hist + k * stride, hoff};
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
  const HistoryLayout& hl = L.history.layout();
  std::byte* const hist = L.history.data();
  const std::size_t stride = L.history.stride();
  const HistoryOffsets hoff = hl.offsets();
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
      hl.zero(hist + k * stride);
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
    const ContactHistory h{hist + k * stride, hoff};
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

}  // namespace dem
