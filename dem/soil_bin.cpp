#include "dem/soil_bin.hpp"
#include "dem/random.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <tuple>

#include "dem/checkpoint.hpp"
#include "dem/timestep.hpp"

#include "dem/bonds.hpp"
#include "dem/terms/registry.hpp"
#include "common/text.hpp"

namespace dem {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("soil_bin." + what); }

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

std::string fmt(double v) { return trench::text::fmt(v, 17); }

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

// ---------------------------------------------------------------------------------------------
// Defaults: Hao et al. (2025), Table 7 (calibrated), Table 1 centre (non-significant factors),
// Section 2.1 (density 1810 kg/m^3, moisture, 2.5 mm mean diameter, layer depths).

SoilLayerSpec SoilBinSpec::paper_layer(const std::string& name) {
  SoilLayerSpec L;
  L.name = name;
  int k;
  if (name == "surface") k = 0;
  else if (name == "middle") k = 1;
  else if (name == "deep") k = 2;
  else throw std::invalid_argument("soil_bin: '" + name + "' is not one of the paper's layers (surface, middle, deep)");
  const double top[] = {0.0, 0.06, 0.15}, bottom[] = {0.06, 0.15, 0.21};
  const double moisture[] = {6.43, 12.19, 11.28};                 // %, Section 2.1
  const double rolling_ss[] = {0.2, 0.198, 0.184};                // Table 7
  const double static_steel[] = {0.396, 0.385, 0.366};            // Table 7
  const double gamma[] = {9.981, 7.078, 8.489};                   // J/m^2, Table 7
  const double Sn[] = {1.703e8, 5.76e8, 7.731e8};                 // N/m^3, Table 7
  const double St[] = {4.724e8, 5.223e8, 2.403e8};                // N/m^3, Table 7
  const double sig[] = {4.893e7, 4.373e7, 1.468e7};               // Pa, Table 7
  const double tau[] = {1.484e7, 1.736e7, 6.601e7};               // Pa, Table 7
  L.top = top[k];
  L.bottom = bottom[k];
  L.moisture = moisture[k];
  L.soil.name = "soil_" + name;
  L.soil.density = 1810;          // Section 2.1: one density for all layers
  // Not in the paper (our choice, DESIGN.md §5): G = 1e7 Pa, nu = 0.3. See the header for the
  // effect on the time step.
  L.soil.shear_modulus = 1e7;
  L.soil.poisson = 0.3;
  InteractionParams& ss = L.soil_soil;
  ss.restitution = 0.5;           // Table 1 centre (X1 not significant)
  ss.static_friction = 0.6;       // Table 1 centre (X2)
  ss.rolling_friction = rolling_ss[k];
  ss.rolling_model = RollingModel::ConstantTorque;   // EDEM's standard rolling friction
  ss.surface_energy = gamma[k];
  ss.damping_rule = DampingRule::Edem;               // DESIGN.md §5: beta = ln e / sqrt(ln^2 e + pi^2)
  ss.bond.enabled = true;
  ss.bond.normal_stiffness = Sn[k];
  ss.bond.shear_stiffness = St[k];
  ss.bond.normal_strength = sig[k];
  ss.bond.shear_strength = tau[k];
  ss.bond.disk_scale = 1.0;
  // Bonds form between touching particles and across the small gaps a settled cohesive bed
  // leaves: distance <= 1.02 (r_i + r_j). The paper's Eq. (1) only asks for a contact radius
  // >= r + alpha_f, and alpha_f (JKR separation) is ~1e-6 m here, so the 2 % is our choice.
  ss.bond.contact_radius_factor = 1.02;
  InteractionParams& st = L.soil_steel;
  st.restitution = 0.35;          // Table 1 centre (X4)
  st.static_friction = static_steel[k];
  st.rolling_friction = 0.3;      // Table 1 centre (X6)
  st.rolling_model = RollingModel::ConstantTorque;
  st.surface_energy = 0;          // the paper gives no soil-steel adhesion
  st.damping_rule = DampingRule::Edem;
  return L;
}

SoilBinSpec SoilBinSpec::paper_defaults() {
  SoilBinSpec s;
  for (const char* n : {"surface", "middle", "deep"}) s.layers.push_back(paper_layer(n));
  s.steel.name = "steel";
  s.steel.density = 7850;
  s.steel.shear_modulus = 7.9e10;
  s.steel.poisson = 0.3;
  return s;
}

double SoilBinSpec::mean_diameter() const { return coarse_grain_diameter > 0 ? coarse_grain_diameter : diameter_mean; }
double SoilBinSpec::std_diameter() const {
  return coarse_grain_diameter > 0 ? diameter_std * coarse_grain_diameter / diameter_mean : diameter_std;
}
double SoilBinSpec::min_diameter() const { return mean_diameter() - truncation * std_diameter(); }
double SoilBinSpec::max_diameter() const { return mean_diameter() + truncation * std_diameter(); }

int SoilBinSpec::layer_index(const std::string& name) const {
  for (std::size_t k = 0; k < layers.size(); ++k)
    if (layers[k].name == name) return static_cast<int>(k);
  return -1;
}

int SoilBinSpec::layer_of_depth(double d) const {
  for (std::size_t k = 0; k < layers.size(); ++k)
    if (d < layers[k].bottom) return static_cast<int>(k);
  return static_cast<int>(layers.size()) - 1;
}

void SoilBinSpec::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(length)) bad("length must be > 0 m");
  if (!pos(width)) bad("width must be > 0 m");
  if (!pos(depth)) bad("depth must be > 0 m");
  if (!pos(diameter_mean)) bad("particle_diameter_mean must be > 0 m");
  if (!(std::isfinite(diameter_std) && diameter_std >= 0)) bad("particle_diameter_std must be >= 0 m");
  if (!(std::isfinite(truncation) && truncation >= 0)) bad("truncation must be >= 0 (in standard deviations)");
  if (!(std::isfinite(coarse_grain_diameter) && coarse_grain_diameter >= 0)) bad("coarse_grain_diameter must be >= 0 m");
  if (!(min_diameter() > 0))
    bad("truncation: mean - truncation x std must stay > 0 (got " + std::to_string(min_diameter()) + " m)");
  if (max_diameter() * 3 > std::min({length, width, depth}))
    bad("particle_diameter: the largest particle (" + std::to_string(max_diameter()) +
        " m) must be smaller than a third of the bin's smallest dimension");
  if (!(std::isfinite(lattice_gap) && lattice_gap >= 0 && lattice_gap < 1)) bad("lattice_gap must be in [0, 1)");
  if (!(packing_estimate > 0.05 && packing_estimate < 0.74)) bad("packing_estimate must be in (0.05, 0.74)");
  if (!(std::isfinite(overfill_height) && overfill_height >= 0)) bad("overfill_height must be >= 0 m");
  if (!(std::isfinite(settle_ke_per_particle) && settle_ke_per_particle >= 0)) bad("settle_ke_per_particle must be >= 0 J");
  if (!pos(settle_speed)) bad("settle_speed must be > 0 m/s");
  if (settle_max_steps < 1) bad("settle_max_steps must be >= 1");
  if (check_every < 1) bad("check_every must be >= 1");
  if (!(std::isfinite(resettle_time) && resettle_time >= 0)) bad("resettle_time must be >= 0 s");
  if (!(std::isfinite(relax_time) && relax_time >= 0)) bad("relax_time must be >= 0 s");
  if (!(std::isfinite(settle_surface_energy_factor) && settle_surface_energy_factor >= 0))
    bad("settle_surface_energy_factor must be >= 0");
  if (!(std::isfinite(settle_friction_factor) && settle_friction_factor >= 0)) bad("settle_friction_factor must be >= 0");
  if (!(std::isfinite(settle_rolling_friction_factor) && settle_rolling_friction_factor >= 0))
    bad("settle_rolling_friction_factor must be >= 0");
  if (!(std::isfinite(settle_gravity_factor) && settle_gravity_factor >= 1 && settle_gravity_factor <= 20))
    bad("settle_gravity_factor must be in [1, 20]");
  if (!(std::isfinite(dt) && dt >= 0)) bad("dt must be >= 0 s (0 = automatic)");
  if (!(rayleigh_fraction > 0 && rayleigh_fraction <= 1)) bad("rayleigh_fraction must be in (0, 1]");
  if (threads < 1 || threads > 256) bad("threads must be in [1, 256]");
  if (!gravity.allFinite()) bad("gravity must be finite");
  if (!(std::isfinite(skin) && skin >= 0)) bad("skin must be >= 0 m");
  if (!pos(max_impact_velocity)) bad("max_impact_velocity must be > 0 m/s");
  if (layers.empty()) bad("layers: at least one layer");
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const SoilLayerSpec& L = layers[k];
    const std::string w = "layers." + std::to_string(k) + " ('" + L.name + "')";
    if (L.name.empty()) bad("layers." + std::to_string(k) + ": a layer needs a name");
    for (std::size_t j = 0; j < k; ++j)
      if (layers[j].name == L.name) bad(w + ": layer names must be unique");
    if (!(L.bottom > L.top)) bad(w + ": bottom must be deeper than top");
    const double expect_top = k == 0 ? 0.0 : layers[k - 1].bottom;
    if (std::abs(L.top - expect_top) > 1e-12)
      bad(w + ".top: layers must be contiguous from the surface down (expected top = " + fmt(expect_top) + ")");
    if (k + 1 == layers.size() && std::abs(L.bottom - depth) > 1e-12)
      bad(w + ".bottom: the deepest layer must end at the bin depth " + fmt(depth) + " m");
    if (L.soil.name.empty()) bad(w + ".material: a material name");
    if (L.soil.name == steel.name) bad(w + ".material: must differ from the wall material '" + steel.name + "'");
    for (std::size_t j = 0; j < k; ++j)
      if (layers[j].soil.name == L.soil.name) bad(w + ".material: every layer needs its own material name");
    if (L.soil_steel.bond.enabled) bad(w + ": soil-steel contacts cannot be bonded");
  }
  for (const auto& c : cross) {
    if (layer_index(c.a) < 0 || layer_index(c.b) < 0 || c.a == c.b)
      bad("cross_layers: '" + c.a + "'-'" + c.b + "' must name two different layers");
  }
}

InteractionParams mix_interactions(const InteractionParams& a, const InteractionParams& b) {
  // each key by the mixing rule its term declares (dem/terms/), then a term switched off (the
  // bond, unless both layers are bonded) keeps no values: its keys take their defaults
  InteractionParams p = a;
  for (const auto& q : terms::interaction_params()) q.spec->set(p, terms::mixed(q.spec->mix, q.spec->get(a), q.spec->get(b)));
  for (const auto& t : terms::registry())
    for (const auto& sw : t.params)
      if (sw.is_switch && sw.get(p) == 0)
        for (const auto& s : t.params)
          if (!s.material()) s.set(p, s.def);
  return p;
}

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
          throw SoilBinError("soil bin: " + name + ": the kinetic energy is not finite at t = " + fmt(sim.time) +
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

  void run(BondModel* bonds) {
    const auto wall0 = std::chrono::steady_clock::now();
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
    const double area = spec.length * spec.width;
    const double overfill =
        spec.overfill_height > 0 ? spec.overfill_height : std::max(0.1 * spec.depth, 3 * spec.mean_diameter());
    const double vp = mean_particle_volume();

    // 0. generation physics: no cohesion (by default), friction as the spec says, gravity x factor
    install_soil_interactions(spec, su, sim, true);
    sim.params.gravity = spec.gravity * spec.settle_gravity_factor;

    // 1. bottom-up, layer by layer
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

    // 2. level the surface at z = 0 (centres above it are removed)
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
    const std::vector<SoilLayerReport> settled = measure_layers(spec, sim);

    // 2b. the layers' full parameters (JKR surface energy, friction) and 1 g; the bed re-settles
    install_soil_interactions(spec, su, sim, false);
    sim.params.gravity = spec.gravity;
    edit_state(sim, [](Simulation::State&) {});   // re-prepares: JKR history flags, adhesion margin
    settle("resettle", spec.resettle_time, 0);

    // 3. layers by settled depth, each with its layer's material
    edit_state(sim, [&](Simulation::State& st) {
      for (std::size_t i = 0; i < st.particles.size(); ++i) {
        const int k = spec.layer_of_depth(-st.particles.x[i].z());
        st.particles.layer[i] = k;
        st.particles.material[i] = su.layer_material[k];
      }
    });

    // 4. bonds at the formation time, then the bonded bed relaxes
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

    // 5. report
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

std::vector<SoilLayerReport> measure_layers(const SoilBinSpec& spec, const Simulation& sim) {
  const auto& p = sim.particles;
  std::vector<SoilLayerReport> out(spec.layers.size());
  std::vector<double> contacts(spec.layers.size(), 0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const SoilLayerSpec& L = spec.layers[k];
    out[k].name = L.name;
    out[k].material = L.soil.name;
    out[k].top = L.top;
    out[k].bottom = L.bottom;
    out[k].moisture = L.moisture;
  }
  std::vector<int> lay(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = -p.x[i].z();
    const int k = spec.layer_of_depth(d);   // clamped: a centre lifted above z = 0 counts in the top layer
    lay[i] = k;
    if (k < 0) continue;
    out[k].particles += 1;
    out[k].mass += p.mass[i];
  }
  // particle-particle contacts per particle: pairs of the half list whose spheres overlap
  const NeighborList& nl = sim.neighbor_list();
  for (std::size_t i = 0; i + 1 < nl.offset.size() && i < p.size(); ++i)
    for (std::uint32_t q = nl.offset[i]; q < nl.offset[i + 1]; ++q) {
      const std::size_t j = static_cast<std::size_t>(nl.nbr[q]);
      const double rs = p.radius[i] + p.radius[j];
      if (sim.params.periodic.min_image(p.x[i] - p.x[j]).squaredNorm() >= rs * rs) continue;
      if (lay[i] >= 0) contacts[lay[i]] += 1;
      if (lay[j] >= 0) contacts[lay[j]] += 1;
    }
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double vol = spec.length * spec.width * (out[k].bottom - out[k].top);
    out[k].bulk_density = out[k].mass / vol;
    out[k].solid_fraction = out[k].bulk_density / spec.layers[k].soil.density;
    out[k].mean_coordination = out[k].particles ? contacts[k] / static_cast<double>(out[k].particles) : 0.0;
  }
  // Interior solid fraction: the fraction of random points inside some sphere, over the layer's
  // box one largest diameter away from the side and end walls, the bottom and the free surface
  // (counting centres there would be biased by the walls' ordered layers of particles).
  if (p.size() > 0) {
    const double band = spec.max_diameter();
    double rmax = 0;
    for (double r : p.radius) rmax = std::max(rmax, r);
    const double h = 2 * rmax;
    const Vec3 lo(0, -0.5 * spec.width, -spec.depth);
    const long nx = std::max(1L, static_cast<long>(std::ceil(spec.length / h)));
    const long ny = std::max(1L, static_cast<long>(std::ceil(spec.width / h)));
    const long nz = std::max(1L, static_cast<long>(std::ceil((spec.depth + h) / h)));   // room above z = 0
    auto cell = [&](const Vec3& x, long& cx, long& cy, long& cz) {
      cx = std::clamp(static_cast<long>(std::floor((x.x() - lo.x()) / h)), 0L, nx - 1);
      cy = std::clamp(static_cast<long>(std::floor((x.y() - lo.y()) / h)), 0L, ny - 1);
      cz = std::clamp(static_cast<long>(std::floor((x.z() - lo.z()) / h)), 0L, nz - 1);
    };
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx * ny * nz));
    for (std::size_t i = 0; i < p.size(); ++i) {
      long cx, cy, cz;
      cell(p.x[i], cx, cy, cz);
      grid[static_cast<std::size_t>((cz * ny + cy) * nx + cx)].push_back(static_cast<std::uint32_t>(i));
    }
    auto inside = [&](const Vec3& q) {
      long cx, cy, cz;
      cell(q, cx, cy, cz);
      for (long dz = -1; dz <= 1; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const long X = cx + dx, Y = cy + dy, Z = cz + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
            for (std::uint32_t i : grid[static_cast<std::size_t>((Z * ny + Y) * nx + X)])
              if ((p.x[i] - q).squaredNorm() < p.radius[i] * p.radius[i]) return true;
          }
      return false;
    };
    Rng rng(0x5eedULL);   // fixed: the measurement is deterministic
    constexpr int kSamples = 100000;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double z_top = -std::max(out[k].top, k == 0 ? band : 0.0);
      const double z_bot = -std::min(out[k].bottom, spec.depth - band);
      const double x0 = band, x1 = spec.length - band, y0 = -0.5 * spec.width + band, y1 = 0.5 * spec.width - band;
      if (!(x1 > x0 && y1 > y0 && z_top > z_bot)) continue;
      int hit = 0;
      for (int q = 0; q < kSamples; ++q) {
        const double ux = rng.uniform(), uy = rng.uniform(), uz = rng.uniform();
        if (inside(Vec3(x0 + (x1 - x0) * ux, y0 + (y1 - y0) * uy, z_bot + (z_top - z_bot) * uz))) ++hit;
      }
      out[k].solid_fraction_interior = static_cast<double>(hit) / kSamples;
    }
  }
  return out;
}

}  // namespace dem
