#include "lab/lab_soil.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "dem/timestep.hpp"

namespace lab {

using dem::Vec3;

double LabSoil::mean_particle_mass() const {
  const double mu = mean_diameter(), sd = std_diameter();
  return layer.soil.density * std::numbers::pi / 6.0 * (mu * mu * mu + 3 * mu * sd * sd);
}

double LabSoil::ke_threshold() const {
  return settle_ke_per_particle > 0 ? settle_ke_per_particle : 0.5 * mean_particle_mass() * settle_speed * settle_speed;
}

void LabSoil::validate() const {
  auto bad = [](const std::string& f, const std::string& what) { throw std::invalid_argument("lab soil: " + f + " " + what); };
  if (!(diameter_mean > 0)) bad("particle_diameter_mean", "must be > 0");
  if (!(diameter_std >= 0)) bad("particle_diameter_std", "must be >= 0");
  if (!(truncation >= 0)) bad("truncation", "must be >= 0");
  if (!(min_diameter() > 0))
    bad("particle_diameter_std", "too large: mean - truncation x std = " + std::to_string(min_diameter()) + " m <= 0");
  if (!(coarse_grain_diameter >= 0)) bad("coarse_grain_diameter", "must be >= 0");
  if (!(rayleigh_fraction > 0 && rayleigh_fraction <= 1)) bad("rayleigh_fraction", "must be in (0, 1]");
  if (!(packing_estimate > 0.05 && packing_estimate < 0.74)) bad("packing_estimate", "must be in (0.05, 0.74)");
  if (!(settle_speed > 0)) bad("settle_speed", "must be > 0");
  if (max_stage_steps < 1) bad("max_stage_steps", "must be >= 1");
  if (check_every < 1) bad("check_every", "must be >= 1");
  if (threads < 1) bad("threads", "must be >= 1");
}

LabSetup setup_lab(const LabSoil& soil, dem::Simulation& sim, bool forms_bonds) {
  soil.validate();
  if (sim.particles.size() != 0 || sim.materials.size() != 0 || !sim.walls.empty())
    throw std::invalid_argument("lab: the simulation must be empty");
  LabSetup su;
  su.soil = sim.materials.add_material(soil.layer.soil);
  su.steel = sim.materials.add_material(soil.steel);
  install_lab_interactions(soil, su, sim, false);
  dem::SimulationParams& P = sim.params;
  P.gravity = soil.gravity;
  P.threads = soil.threads;
  P.max_impact_velocity = soil.max_impact_velocity;
  P.skin = 0.2 * soil.max_diameter();
  dem::ParticleStore probe;
  probe.add(1, 0.5 * soil.min_diameter(), soil.layer.soil.density, su.soil, Vec3::Zero());
  su.time_step = dem::compute_time_step_report(probe, sim.materials, sim.walls, 1.0, P.max_impact_velocity,
                                               forms_bonds ? dem::BondScope{} : dem::no_bonds());
  if (soil.dt > 0) {
    su.time_step.dt = P.dt = soil.dt;
    su.time_step.dt_set_by = "dt";
  } else {
    P.dt = dem::choose_time_step(su.time_step, soil.rayleigh_fraction, P.time_step_fraction);
  }
  P.dt_set_by = su.time_step.dt_set_by;
  return su;
}

void install_lab_interactions(const LabSoil& soil, const LabSetup& su, dem::Simulation& sim, bool settling) {
  dem::InteractionParams ss = soil.layer.soil_soil, st = soil.layer.soil_steel;
  if (settling) {
    ss.surface_energy *= soil.settle_surface_energy_factor;
    st.surface_energy *= soil.settle_surface_energy_factor;
  }
  st.bond.enabled = false;   // walls are never bonded
  sim.materials.set_interaction(su.soil, su.soil, ss);
  sim.materials.set_interaction(su.soil, su.steel, st);
  sim.materials.set_interaction(su.steel, su.steel, dem::InteractionParams{});
  if (sim.initialized()) {
    dem::Simulation::State s = sim.capture();
    sim.restore(std::move(s));
  }
}

double draw_diameter(const LabSoil& soil, LabRng& rng) {
  const double mu = soil.mean_diameter(), sd = soil.std_diameter();
  if (sd <= 0) return mu;
  for (;;) {
    const double z = rng.normal();
    if (std::abs(z) <= soil.truncation) return mu + sd * z;
  }
}

std::size_t particles_for(const LabSoil& soil, double radius, double height) {
  const double mu = soil.mean_diameter(), sd = soil.std_diameter();
  const double vp = std::numbers::pi / 6.0 * (mu * mu * mu + 3 * mu * sd * sd);
  return static_cast<std::size_t>(std::ceil(std::numbers::pi * radius * radius * height * soil.packing_estimate / vp));
}

std::size_t fill_cylinder(const LabSoil& soil, const LabSetup& su, dem::Simulation& sim, double cx, double cy,
                          double radius, double z0, std::size_t count, LabRng& rng) {
  const double dmax = soil.max_diameter();
  const double s = dmax * (1 + soil.lattice_gap);
  const double rin = radius - 0.5 * dmax - 0.5 * soil.lattice_gap * dmax;
  if (rin <= 0) throw LabError("lab: the cylinder of radius " + std::to_string(radius) + " m is too narrow for d_max");
  std::vector<std::pair<double, double>> sites;
  const int n = static_cast<int>(std::floor(rin / s));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      if (std::hypot(i * s, j * s) <= rin - 0.5 * s * 0.0) sites.emplace_back(i * s, j * s);
  if (sites.empty()) sites.emplace_back(0.0, 0.0);
  dem::Id next = 1;
  for (dem::Id id : sim.particles.id) next = std::max(next, id + 1);
  const bool was_init = sim.initialized();
  dem::Simulation::State st;
  if (was_init) st = sim.capture();
  dem::ParticleStore& P = was_init ? st.particles : sim.particles;
  std::size_t made = 0;
  for (int lv = 0; made < count; ++lv) {
    for (const auto& [sx, sy] : sites) {
      if (made >= count) break;
      const double d = draw_diameter(soil, rng);
      const double slack = std::max(0.0, s - d);
      const double jx = (rng.uniform() - 0.5) * slack * 0.5, jy = (rng.uniform() - 0.5) * slack * 0.5;
      const double jz = (rng.uniform() - 0.5) * slack;
      double x = sx + jx, y = sy + jy;
      const double rr = std::hypot(x, y), lim = rin + 0.5 * (dmax - d);
      if (rr > lim) {
        x *= lim / rr;
        y *= lim / rr;
      }
      const Vec3 pos(cx + x, cy + y, z0 + s * (lv + 0.5) + jz);
      P.add(next++, 0.5 * d, soil.layer.soil.density, su.soil, pos);
      if (was_init) st.x_build.push_back(pos);
      ++made;
    }
  }
  if (was_init) sim.restore(std::move(st));
  else sim.invalidate_lists();
  return made;
}

void remove_particles(dem::Simulation& sim, const std::vector<char>& drop) {
  if (std::none_of(drop.begin(), drop.end(), [](char c) { return c != 0; })) return;
  if (!sim.initialized()) {
    sim.particles.remove_if(drop);
    sim.invalidate_lists();
    return;
  }
  dem::Simulation::State s = sim.capture();
  std::vector<dem::Id> gone;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (drop[i]) gone.push_back(s.particles.id[i]);
  std::sort(gone.begin(), gone.end());
  auto is_gone = [&](dem::Id id) { return id >= 0 && std::binary_search(gone.begin(), gone.end(), id); };
  s.particles.remove_if(drop);
  std::size_t k = 0;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (!drop[i]) s.x_build[k++] = s.x_build[i];
  s.x_build.resize(k);
  s.contacts.keep_if([&](const dem::SavedContacts::Ids& c) { return !is_gone(c.a) && !is_gone(c.b); });
  sim.restore(std::move(s));
}

SettleResult settle(dem::Simulation& sim, const std::string& stage, double min_time, double threshold,
                    long long max_steps, int check_every, const StepHook& before_step, const ProgressHook& progress) {
  if (!sim.initialized()) sim.initialize();
  SettleResult r;
  const double t0 = sim.time;
  const double n = std::max<std::size_t>(1, sim.particles.size());
  for (;;) {
    if (before_step) before_step(sim);
    sim.step();
    ++r.steps;
    if (r.steps % check_every == 0 || r.steps >= max_steps) {
      r.ke_per_particle = sim.kinetic_energy() / n;
      if (progress) progress(stage, sim.time, r.steps);
      if (!std::isfinite(r.ke_per_particle))
        throw LabError("lab: " + stage + ": the kinetic energy is not finite at t = " + std::to_string(sim.time) +
                       " s (unstable; reduce dt)");
      if (sim.time - t0 >= min_time && r.ke_per_particle < threshold) break;
      if (r.steps >= max_steps) {
        std::ostringstream os;
        os << "lab: " << stage << " did not settle: kinetic energy per particle " << r.ke_per_particle
           << " J is above the threshold " << threshold << " J after " << r.steps << " steps (" << sim.time - t0
           << " s simulated); raise max_stage_steps or settle_ke_per_particle";
        throw LabError(os.str());
      }
    }
  }
  r.time = sim.time - t0;
  return r;
}

}  // namespace lab
