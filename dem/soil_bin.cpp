// The soil bin's construction (issue #3): setup_soil_bin (materials, interactions, walls, the time
// step) and build_soil_bin, one function per stage (Builder::run). The spec, its checks and the
// mixing rule are in soil_bin_spec.cpp, the layer measurements of the report in
// soil_bin_measure.cpp, the summary and the state file in soil_bin_file.cpp.
#include "dem/soil_bin.hpp"
#include "dem/random.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "common/text.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "dem/timestep.hpp"

namespace dem {

namespace {

// The packing's random numbers (dem/random.hpp).
struct Rng : PackingRng {
  explicit Rng(std::uint64_t seed) : PackingRng(seed, PackingRng::kSoilBin) {}
};

// Per-cell highest particle centre over an xy grid of cells about 2 d_max wide.
struct SurfaceStats {
  double mean = 0, min = 0, p10 = 0;
};
SurfaceStats surface_stats(const SoilBinSpec& spec, const ParticleStore& p, double dmax) {
  const int nx = std::max(1, static_cast<int>(spec.length / (2 * dmax)));
  const int ny = std::max(1, static_cast<int>(spec.width / (2 * dmax)));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, -spec.depth);
  for (std::size_t i = 0; i < p.size(); ++i) {
    int cx = static_cast<int>(p.x[i].x() / spec.length * nx);
    int cy = static_cast<int>((p.x[i].y() + 0.5 * spec.width) / spec.width * ny);
    cx = std::clamp(cx, 0, nx - 1);
    cy = std::clamp(cy, 0, ny - 1);
    double& t = top[static_cast<std::size_t>(cy) * nx + cx];
    t = std::max(t, p.x[i].z());
  }
  SurfaceStats s;
  double sum = 0;
  for (double t : top) sum += t;
  s.mean = sum / top.size();
  std::vector<double> sorted = top;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.p10 = sorted[sorted.size() / 10];
  return s;
}

// Changes the particle set of an initialised simulation through capture()/restore(): the
// neighbour list and contact history are rebuilt by particle id, so adding, removing or
// re-materialising particles never leaves stale indices behind.
template <class F>
void edit_state(Simulation& sim, F&& edit) {
  if (!sim.initialized()) {
    Simulation::State s;
    s.particles = std::move(sim.particles);
    s.x_build = s.particles.x;
    edit(s);
    sim.particles = std::move(s.particles);
    sim.invalidate_lists();
    return;
  }
  Simulation::State s = sim.capture();
  edit(s);
  sim.restore(s);
}


void remove_from_state(Simulation::State& s, const std::vector<char>& drop) {
  std::vector<Id> gone;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (drop[i]) gone.push_back(s.particles.id[i]);
  if (gone.empty()) return;
  std::sort(gone.begin(), gone.end());
  auto is_gone = [&](Id id) { return id >= 0 && std::binary_search(gone.begin(), gone.end(), id); };
  s.particles.remove_if(drop);
  std::size_t k = 0;
  for (std::size_t i = 0; i < drop.size(); ++i)
    if (!drop[i]) s.x_build[k++] = s.x_build[i];
  s.x_build.resize(k);
  s.contacts.keep_if([&](const SavedContacts::Ids& c) { return !is_gone(c.a) && !is_gone(c.b); });
}


// Pairs whose bonded interaction allows a bond at their present distance:
// |x_i - x_j| <= (r_i + r_j) x contact_radius_factor (the formation rule of dem/bonds.hpp),
// counted independently of the bond model with a cell grid.
std::size_t count_rule_pairs(const Simulation& sim) {
  const ParticleStore& p = sim.particles;
  const std::size_t n = p.size();
  if (n < 2) return 0;
  double rmax = 0, fmax = 1;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const int nm = sim.materials.size();
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b)
      if (sim.materials.has_interaction(a, b) && sim.materials.law(a, b).bond.enabled)
        fmax = std::max(fmax, sim.materials.law(a, b).bond.contact_radius_factor);
  const PeriodicBox& box = sim.params.periodic;
  std::vector<Vec3> xw(p.x);
  if (box.any())
    for (auto& xi : xw) xi = box.wrap(xi);
  CellGrid grid;
  grid.build(xw, 2 * rmax * fmax, box.any() ? &box : nullptr);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    grid.cell_coords(xw[i], cx, cy, cz);
    grid.for_each_adjacent(cx, cy, cz, [&](int c) {
      for (std::int32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(grid.items[k]);
        if (j <= i) continue;
        const ContactLaw& L = sim.materials.law(p.material[i], p.material[j]);
        if (!L.bond.enabled) continue;
        const double lim = (p.radius[i] + p.radius[j]) * L.bond.contact_radius_factor;
        if (box.min_image(p.x[i] - p.x[j]).squaredNorm() <= lim * lim) ++count;
      }
    });
  }
  return count;
}

}  // namespace

void install_soil_interactions(const SoilBinSpec& spec, const SoilBinSetup& su, Simulation& sim, bool settling) {
  auto eff = [&](InteractionParams p) {
    if (settling) {
      p.surface_energy *= spec.settle_surface_energy_factor;
      p.static_friction *= spec.settle_friction_factor;
      p.rolling_friction *= spec.settle_rolling_friction_factor;
    }
    return p;
  };
  const int n = static_cast<int>(spec.layers.size());
  for (int a = 0; a < n; ++a) {
    sim.materials.set_interaction(su.layer_material[a], su.layer_material[a], eff(spec.layers[a].soil_soil));
    sim.materials.set_interaction(su.layer_material[a], su.steel, eff(spec.layers[a].soil_steel));
    for (int b = a + 1; b < n; ++b)
      sim.materials.set_interaction(su.layer_material[a], su.layer_material[b],
                                    eff(mix_interactions(spec.layers[a].soil_soil, spec.layers[b].soil_soil)));
  }
  for (const auto& c : spec.cross)
    sim.materials.set_interaction(su.layer_material[spec.layer_index(c.a)], su.layer_material[spec.layer_index(c.b)],
                                  eff(c.params));
}

SoilBinSetup setup_soil_bin(const SoilBinSpec& spec, Simulation& sim) {
  spec.validate();
  if (sim.particles.size() != 0 || sim.materials.size() != 0 || !sim.walls.empty())
    throw std::invalid_argument("soil bin: the simulation must be empty (no particles, materials or walls)");
  SoilBinSetup su;
  for (const auto& L : spec.layers) su.layer_material.push_back(sim.materials.add_material(L.soil));
  su.steel = sim.materials.add_material(spec.steel);
  const int n = static_cast<int>(spec.layers.size());
  install_soil_interactions(spec, su, sim, false);
  // walls: ends, sides, bottom (planes facing into the bin); no lid
  const double L = spec.length, hw = 0.5 * spec.width, D = spec.depth;
  auto plane = [&](const char* name, Vec3 p, Vec3 nrm) {
    Wall w;
    w.name = name;
    w.type = WallType::Plane;
    w.material = su.steel;
    w.point = p;
    w.normal = nrm;
    sim.walls.push_back(w);
  };
  plane("bin_start", Vec3(0, 0, 0), Vec3(1, 0, 0));
  plane("bin_end", Vec3(L, 0, 0), Vec3(-1, 0, 0));
  if (spec.periodic_sides) {   // y wraps over the bin's width
    sim.params.periodic.axis = {false, true, false};
    sim.params.periodic.lo = Vec3(0, -hw, -D);
    sim.params.periodic.hi = Vec3(L, hw, 0);
  } else {
    plane("bin_right", Vec3(0, -hw, 0), Vec3(0, 1, 0));
    plane("bin_left", Vec3(0, hw, 0), Vec3(0, -1, 0));
  }
  plane("bin_bottom", Vec3(0, 0, -D), Vec3(0, 0, 1));
  // params; the time step from one smallest particle per layer
  SimulationParams& P = sim.params;
  P.gravity = spec.gravity;
  P.threads = spec.threads;
  P.max_impact_velocity = spec.max_impact_velocity;
  P.skin = spec.skin > 0 ? spec.skin : 0.2 * spec.max_diameter();
  ParticleStore probe;
  for (int a = 0; a < n; ++a)
    probe.add(a + 1, 0.5 * spec.min_diameter(), spec.layers[a].soil.density, su.layer_material[a], Vec3(0.5 * L, 0, -0.5 * D));
  // bond limits only when this bin forms bonds (a loaded bonded state re-checks, dem/bonds.cpp)
  su.time_step = compute_time_step_report(probe, sim.materials, sim.walls, 1.0, P.max_impact_velocity,
                                          spec.form_bonds ? BondScope{} : no_bonds());
  if (spec.dt > 0) {
    su.time_step.dt = P.dt = spec.dt;
    su.time_step.dt_set_by = "soil_bin.dt";
  } else {
    P.dt = choose_time_step(su.time_step, spec.rayleigh_fraction, P.time_step_fraction);
  }
  P.dt_set_by = su.time_step.dt_set_by;
  return su;
}

// ---------------------------------------------------------------------------------------------

namespace {

struct Builder {
  const SoilBinSpec& spec;
  Simulation& sim;
  const SoilBinProgressFn& progress;
  SoilBinReport& rep;
  SoilBinSetup su;
  Rng rng;
  Id next_id = 1;
  double threshold = 0;

  Builder(const SoilBinSpec& s, Simulation& m, const SoilBinProgressFn& p, SoilBinReport& r)
      : spec(s), sim(m), progress(p), rep(r), rng(s.seed) {}

  double diameter() {
    const double mu = spec.mean_diameter(), sd = spec.std_diameter();
    if (sd <= 0) return mu;
    for (;;) {
      const double z = rng.normal();
      if (std::abs(z) <= spec.truncation) return mu + sd * z;
    }
  }
  // E[pi d^3 / 6] of the (untruncated) normal: pi/6 (mu^3 + 3 mu sd^2)
  double mean_particle_volume() const {
    const double mu = spec.mean_diameter(), sd = spec.std_diameter();
    return std::numbers::pi / 6.0 * (mu * mu * mu + 3 * mu * sd * sd);
  }

  // A jittered lattice of `count` particles of layer k above z0.
  std::size_t generate(int k, std::size_t count, double z0) {
    const double dmax = spec.max_diameter();
    const double s = dmax * (1 + spec.lattice_gap);
    const int nx = std::max(1, static_cast<int>(spec.length / s));
    const int ny = std::max(1, static_cast<int>(spec.width / s));
    const double sx = spec.length / nx, sy = spec.width / ny, sz = s;
    const std::size_t per_level = static_cast<std::size_t>(nx) * ny;
    const std::size_t levels = (count + per_level - 1) / per_level;
    const int mat = su.layer_material[k];
    const double rho = spec.layers[k].soil.density;
    std::size_t made = 0;
    edit_state(sim, [&](Simulation::State& st) {
      for (std::size_t lv = 0; lv < levels; ++lv) {
        std::vector<std::size_t> sites(per_level);
        for (std::size_t q = 0; q < per_level; ++q) sites[q] = q;
        const std::size_t take = std::min(per_level, count - made);
        if (take < per_level)   // partial top level: random sites (Fisher-Yates on the seed)
          for (std::size_t q = per_level - 1; q > 0; --q) std::swap(sites[q], sites[static_cast<std::size_t>(rng.uniform() * (q + 1))]);
        for (std::size_t q = 0; q < take; ++q) {
          const std::size_t site = sites[q];
          const int ix = static_cast<int>(site % nx), iy = static_cast<int>(site / nx);
          const double d = diameter();
          auto jit = [&](double cell) { return (rng.uniform() - 0.5) * std::max(0.0, cell - d); };
          const Vec3 x(sx * (ix + 0.5) + jit(sx), -0.5 * spec.width + sy * (iy + 0.5) + jit(sy),
                       z0 + sz * (lv + 0.5) + jit(sz));
          st.particles.add(next_id++, 0.5 * d, rho, mat, x, Vec3::Zero(), Vec3::Zero(), k);
          st.particles.f.back() = st.particles.mass.back() * sim.params.gravity;
          st.x_build.push_back(x);
          ++made;
        }
      }
    });
    rep.generated += made;
    return made;
  }

  double ke_per_particle() const {
    return sim.particles.size() ? sim.kinetic_energy() / static_cast<double>(sim.particles.size()) : 0.0;
  }

  // Steps until min_time has passed and the kinetic energy per particle is below the threshold.
  SoilStageReport settle(const std::string& name, double min_time, std::size_t added) {
    if (!sim.initialized()) sim.initialize();
    SoilStageReport sr;
    sr.name = name;
    sr.added = added;
    const double t0 = sim.time;
    const auto w0 = std::chrono::steady_clock::now();
    long long s = 0;
    for (;;) {
      sim.step();
      ++s;
      if (s % spec.check_every == 0 || s >= spec.settle_max_steps) {
        const double ke = ke_per_particle();
        if (!std::isfinite(ke))
          throw SoilBinError("soil bin: " + name + ": the kinetic energy is not finite at t = " + trench::text::fmt(sim.time, 17) +
                             " s (unstable; reduce soil_bin.dt)");
        if (progress) progress({name, sim.time, s, spec.settle_max_steps, ke, threshold, sim.particles.size()});
        if (sim.time - t0 >= min_time && ke < threshold) {
          sr.ke_per_particle = ke;
          break;
        }
        if (s >= spec.settle_max_steps) {
          std::ostringstream os;
          os << "soil bin: " << name << " did not settle: kinetic energy per particle " << ke << " J is above the threshold "
             << threshold << " J after " << s << " steps (" << (sim.time - t0) << " s simulated, "
             << sim.particles.size() << " particles); raise soil_bin.settle_max_steps or soil_bin.settle_ke_per_particle";
          throw SoilBinError(os.str());
        }
      }
    }
    sr.steps = s;
    sr.time = sim.time - t0;
    sr.particles = sim.particles.size();
    sr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    rep.settle_steps += s;
    rep.settle_time += sr.time;
    rep.stages.push_back(sr);
    return sr;
  }

  double bed_top() const {   // highest particle top, or the bottom when empty
    double z = -spec.depth;
    for (std::size_t i = 0; i < sim.particles.size(); ++i) z = std::max(z, sim.particles.x[i].z() + sim.particles.radius[i]);
    return z;
  }

  double fall_time(double z_from, double z_to) const {
    const double g = std::max(1e-12, -spec.gravity.z());
    return std::sqrt(2 * std::max(0.0, z_from - z_to) / g);
  }

  // 0. materials, walls, parameters and the time step (setup_soil_bin); the settling threshold
  void set_up() {
    su = setup_soil_bin(spec, sim);
    rep.dt = sim.params.dt;
    rep.rayleigh = su.time_step.rayleigh;
    rep.stable = su.time_step.stable;
    rep.limiting = su.time_step.limiting;
    rep.dt_set_by = su.time_step.dt_set_by;
    rep.diameter_mean = spec.mean_diameter();
    rep.diameter_std = spec.std_diameter();
    rep.diameter_min = spec.min_diameter();
    rep.diameter_max = spec.max_diameter();
    rep.coarse_grained = spec.coarse_grain_diameter > 0;
    const double m_mean = spec.layers.back().soil.density * mean_particle_volume();
    threshold = spec.settle_ke_per_particle > 0 ? spec.settle_ke_per_particle
                                                : 0.5 * m_mean * spec.settle_speed * spec.settle_speed;
    rep.settle_threshold = threshold;
  }

  // 1. the generation physics (no cohesion by default, friction as the spec says, gravity x
  // factor), then the layers bottom-up, each generated above the bed so far and settled
  void fill_layers() {
    const double area = spec.length * spec.width;
    const double overfill =
        spec.overfill_height > 0 ? spec.overfill_height : std::max(0.1 * spec.depth, 3 * spec.mean_diameter());
    const double vp = mean_particle_volume();
    install_soil_interactions(spec, su, sim, true);
    sim.params.gravity = spec.gravity * spec.settle_gravity_factor;

    double surface = -spec.depth;   // settled surface estimate
    for (int k = static_cast<int>(spec.layers.size()) - 1; k >= 0; --k) {
      const SoilLayerSpec& L = spec.layers[k];
      double phi = spec.packing_estimate;
      if (sim.particles.size() > 0) {   // measured solid fraction of the bed so far
        double vs = 0;
        for (double r : sim.particles.radius) vs += 4.0 / 3.0 * std::numbers::pi * r * r * r;
        phi = std::clamp(vs / (area * (surface + spec.depth)), 0.05, 0.74);
      }
      const double target = -L.top + (k == 0 ? overfill : 0.0);
      const double h = target - surface;
      if (h <= 0) continue;
      const std::size_t count = static_cast<std::size_t>(std::ceil(area * h * phi / vp));
      const double z0 = bed_top() + 0.5 * spec.lattice_gap * spec.max_diameter();
      const std::size_t made = generate(k, count, z0);
      const double top = bed_top();
      settle("settle " + L.name, 1.2 * fall_time(top, surface) + spec.check_every * sim.params.dt, made);
      const SurfaceStats ss = surface_stats(spec, sim.particles, spec.max_diameter());
      surface = ss.mean;   // the mean highest centre per cell: above the mean surface, below the peaks
    }
  }

  // 2. level the surface at z = 0 (centres above it are removed); the layers as settled
  std::vector<SoilLayerReport> level_surface() {
    const SurfaceStats ss = surface_stats(spec, sim.particles, spec.max_diameter());
    rep.surface_mean_before_trim = ss.mean;
    rep.surface_min_before_trim = ss.min;
    if (ss.p10 < 0) {
      std::ostringstream os;
      os << "soil bin: the settled bed does not reach the surface z = 0 everywhere (10th percentile of the per-cell "
            "highest centre: "
         << ss.p10 << " m, mean " << ss.mean << " m); raise soil_bin.overfill_height";
      throw SoilBinError(os.str());
    }
    std::vector<char> drop(sim.particles.size(), 0);
    std::size_t trimmed = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if (sim.particles.x[i].z() > 0) {
        drop[i] = 1;
        ++trimmed;
      }
    edit_state(sim, [&](Simulation::State& st) { remove_from_state(st, drop); });
    rep.trimmed = trimmed;
    return measure_layers(spec, sim);
  }

  // 2b. the layers' full parameters (JKR surface energy, friction) and 1 g; the bed re-settles
  void resettle() {
    install_soil_interactions(spec, su, sim, false);
    sim.params.gravity = spec.gravity;
    edit_state(sim, [](Simulation::State&) {});   // re-prepares: JKR history flags, adhesion margin
    settle("resettle", spec.resettle_time, 0);
  }

  // 3. layers by settled depth, each with its layer's material
  void assign_layers() {
    edit_state(sim, [&](Simulation::State& st) {
      for (std::size_t i = 0; i < st.particles.size(); ++i) {
        const int k = spec.layer_of_depth(-st.particles.x[i].z());
        st.particles.layer[i] = k;
        st.particles.material[i] = su.layer_material[k];
      }
    });
  }

  // 4. bonds at the formation time, then the bonded bed relaxes
  void bond_and_relax(BondModel* bonds) {
    rep.bonds_enabled = bonds != nullptr && spec.form_bonds;
    if (rep.bonds_enabled) {
      const auto f0 = std::chrono::steady_clock::now();
      bonds->set_formation_time(sim.time);
      bonds->form_bonds();
      rep.bond_formation_wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
      rep.bonds_formed = static_cast<std::size_t>(bonds->formed());
      const auto& P = sim.particles;
      for (const Bond& bd : bonds->bonds()) {
        const double rs = P.radius[bd.ia] + P.radius[bd.ib];
        rep.max_bond_gap_ratio =
            std::max(rep.max_bond_gap_ratio, sim.params.periodic.min_image(P.x[bd.ia] - P.x[bd.ib]).norm() / rs);
      }
      rep.bond_rule_pairs = count_rule_pairs(sim);
    }
    settle("relax", spec.relax_time, 0);
    if (rep.bonds_enabled) {
      rep.bonds_broken = static_cast<std::size_t>(bonds->broken());
      rep.bonds_active = static_cast<std::size_t>(bonds->active());
      rep.bonds_per_particle = static_cast<double>(bonds->bonds_per_particle());
    }
  }

  // 5. the report of the finished bed (`settled`: the layers before the full physics)
  void report(const BondModel* bonds, const std::vector<SoilLayerReport>& settled) {
    rep.particles = sim.particles.size();
    rep.ke_per_particle = ke_per_particle();
    rep.contacts = sim.contact_count();
    rep.mean_coordination = rep.particles ? 2.0 * static_cast<double>(rep.contacts) / rep.particles : 0.0;
    rep.layers = measure_layers(spec, sim);
    for (std::size_t k = 0; k < rep.layers.size(); ++k) rep.layers[k].solid_fraction_settled = settled[k].solid_fraction;
    if (rep.bonds_enabled) {
      const auto by_layer = bonds->broken_by_layer();
      for (std::size_t k = 0; k < rep.layers.size() && k < by_layer.size(); ++k)
        rep.layers[k].bonds_broken = static_cast<std::size_t>(by_layer[k]);
    }
    for (std::size_t i = 0; i < sim.particles.size(); ++i) {
      const double d = -sim.particles.x[i].z();
      const SoilLayerSpec& L = spec.layers[sim.particles.layer[i]];
      const double out = std::max(L.top - d, d - L.bottom);
      if (out > 0 && spec.layer_of_depth(d) != sim.particles.layer[i]) {
        ++rep.layer_mismatches;
        rep.max_layer_mismatch = std::max(rep.max_layer_mismatch, out);
      }
    }
  }

  void run(BondModel* bonds) {
    const auto wall0 = std::chrono::steady_clock::now();
    set_up();
    fill_layers();
    const std::vector<SoilLayerReport> settled = level_surface();
    resettle();
    assign_layers();
    bond_and_relax(bonds);
    report(bonds, settled);
    rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  }
};


}  // namespace

SoilBinReport build_soil_bin(const SoilBinSpec& spec, Simulation& sim, BondModel* bonds, const SoilBinProgressFn& progress) {
  SoilBinReport rep;
  Builder b(spec, sim, progress, rep);
  b.run(bonds);
  return rep;
}
}  // namespace dem
