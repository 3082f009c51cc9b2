// dem::Simulation: set-up checks, the time step, the step's stages in order and the diagnostics.
// The stages themselves: simulation_rebuild.cpp (neighbour lists and history carry-over),
// simulation_forces.cpp (pair, wall and external forces), simulation_state.cpp (capture, restore,
// saved contacts).
#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "dem/contact_law.hpp"
#include "dem/simulation_stages.hpp"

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

using detail::fail;
using detail::StageTimer;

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
  // the history slots of the terms the laws switch on (the wall and tool contacts keep no warm start)
  pair_layout_ = HistoryLayout::for_laws(materials, true);
  wall_layout_ = HistoryLayout::for_laws(materials, false);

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

}  // namespace dem
