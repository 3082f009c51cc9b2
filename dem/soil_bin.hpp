#pragma once
// The stratified soil bin (issue #3): a box of bonded, cohesive soil particles in three layers
// after Hao et al. (2025), Agronomy 15, 1421, Sections 2.1-2.3 and Table 7.
//
// Frame (DESIGN.md §5): x along travel, y across, z up; after levelling z = 0 is the free
// surface, so the bin spans x in [0, length], y in [-width/2, width/2], z in [-depth, 0].
// Five steel walls (two ends, two sides, bottom); no lid.
//
// Layers are given by depth below the free surface (top < bottom, metres, positive down); each
// has its own material and its own soil-soil and soil-steel interaction (Table 7 for the
// calibrated factors, the centre of Table 1 for the non-significant ones). Pairs of different
// layers use the mixing rule of mix_interactions().
//
// Generation (build_soil_bin): layers are filled bottom-up, each as a jittered lattice of random
// sizes (truncated normal diameters, or a coarse-grained size) above the bed settled so far,
// then settled under gravity until the kinetic energy per particle falls below a threshold --
// without cohesion by default (settle_surface_energy_factor = 0, see SoilBinSpec); the top layer
// is overfilled, particles whose centres lie above z = 0 are removed (level surface), the
// layers' full parameters (JKR surface energy, friction) are switched on, the bed re-settles,
// every particle gets the layer (and material) of its settled depth, bonds form (Bonding V2,
// dem/bonds.hpp) and the bonded bed relaxes. Deterministic for a seed and thread count.
//
// Soil elastic constants are not in the paper (see paper_defaults()): we take G = 1e7 Pa and
// nu = 0.3 for every layer. The Rayleigh step scales as 1/sqrt(G): for a 2.5 mm particle
// (r_min of the default distribution 1.0 mm) T_R = 4.57e-5 s, so 15 % of it is 6.9e-6 s; the
// paper's 3e-6 s at 15 % Rayleigh implies a stiffer soil (G of order 5e7-1e8 Pa). The coarse
// grained field bin (10 mm) has T_R = 1.8e-4 s (r_min 4 mm).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/material.hpp"
#include "dem/simulation.hpp"

namespace dem {

class BondModel;   // dem/bonds.hpp (Bonding V2)

struct SoilBinError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SoilLayerSpec {
  std::string name;          // e.g. "surface"
  double top = 0;            // depth of the layer's top below the free surface, m
  double bottom = 0;         // depth of its bottom, m (> top)
  double moisture = 0;       // %, metadata only (paper Section 2.1)
  Material soil;             // name = the material name, e.g. "soil_surface"
  InteractionParams soil_soil;    // with its Bonding V2 parameters
  InteractionParams soil_steel;   // bond disabled (walls and tools are never bonded)
};

// A cross-layer pair whose interaction is given instead of mixed.
struct CrossLayerSpec {
  std::string a, b;          // layer names
  InteractionParams params;
};

struct SoilBinSpec {
  // geometry, m
  double length = 1.2, width = 0.6, depth = 0.21;
  std::vector<SoilLayerSpec> layers;      // top-down, contiguous, covering [0, depth]
  std::vector<CrossLayerSpec> cross;      // overrides of the mixing rule
  Material steel;                         // walls
  // particle sizes, m
  double diameter_mean = 2.5e-3;
  double diameter_std = 0.25e-3;
  double truncation = 2.0;                // the distribution is cut at mean +- truncation x std
  double coarse_grain_diameter = 0;       // > 0: use this mean, std scaled by the same factor
  // generation
  std::uint64_t seed = 1;
  double lattice_gap = 0.05;              // lattice spacing = d_max (1 + gap)
  double packing_estimate = 0.5;          // solid fraction assumed for the first (deepest) layer
  double overfill_height = 0;             // m of extra settled bed above z = 0; 0 = max(0.1 depth, 3 d_mean)
  double settle_ke_per_particle = 0;      // J; 0 = 1/2 m_mean (settle_speed)^2
  // m/s, for the automatic threshold. 5 mm/s: with the paper's constant-torque rolling friction a
  // few particles keep rocking, and 1 mm/s takes about 4x the steps (tiny-bin test: 85k vs 22k
  // steps for the deep layer).
  double settle_speed = 5e-3;
  long long settle_max_steps = 400000;    // per settling stage
  int check_every = 50;                   // steps between kinetic-energy checks
  double resettle_time = 0.02;            // s, minimum re-settling after the trim
  double relax_time = 0.02;               // s, minimum relaxation of the bonded bed
  bool form_bonds = true;
  // The bin's sides (y = +-width/2): "walls", smooth steel planes (the paper's bin), or periodic
  // (the soil beside a field trench is held by more soil, issue #19): the y axis then wraps with
  // the bin's width as its period; the ends and the bottom keep their walls.
  bool periodic_sides = false;
  // Settling without cohesion (EDEM practice: generate, settle, then switch cohesion and bonds
  // on). While the layers rain down and settle, every soil pair (soil-soil, cross-layer and
  // soil-steel) uses its layer's parameters with the surface energy, static friction and rolling
  // friction multiplied by these factors; the layers' full parameters are switched on after the
  // trim, before the re-settling, the bond formation and the relaxation. Whole-layer solid
  // fractions of cases/soil_bin_small.toml (5 mm particles, 120 x 60 x 60 mm) by settling laws:
  //   paper's JKR on while raining (1, 1, 1)                 0.34-0.38  (the old procedure)
  //   no cohesion, full friction and rolling (0, 1, 1)       0.48-0.51
  //   no cohesion, no rolling friction (0, 1, 0)             0.56-0.57
  //   no cohesion, half friction, no rolling (0, 0.5, 0)     0.57-0.58  (the default)
  //   frictionless (0, 0, 0)                                 0.61-0.63  (twice the steps)
  double settle_surface_energy_factor = 0.0;
  double settle_friction_factor = 0.5;
  double settle_rolling_friction_factor = 0.0;
  // Gentle compaction: gravity x this factor while the layers settle (back to 1 x after the
  // trim). 1 = none. Weak for a cohesionless frictional bed: 5 g with (0, 1, 1) above gave
  // 0.49-0.52 instead of 0.48-0.51 (packing is set by friction, not by the load).
  double settle_gravity_factor = 1.0;
  // simulation
  double dt = 0;                          // s; 0 = min(rayleigh_fraction x Rayleigh, 0.9 x allowed)
  double rayleigh_fraction = 0.15;        // the paper's choice (Section 2.4)
  int threads = 1;
  Vec3 gravity = Vec3(0, 0, -9.81);
  double skin = 0;                        // m; 0 = 0.2 d_max
  double max_impact_velocity = 2.0;       // m/s, for the Hertz step limit

  // The paper's three layers (Table 7, Table 1 centre for the rest) in the default 1.2 x 0.6 x
  // 0.21 m bin with 2.5 mm particles.
  static SoilBinSpec paper_defaults();
  static SoilLayerSpec paper_layer(const std::string& name);   // "surface", "middle" or "deep"

  // Resolved size distribution (coarse graining applied).
  double mean_diameter() const;
  double std_diameter() const;
  double min_diameter() const;
  double max_diameter() const;
  // Throws std::invalid_argument naming the field.
  void validate() const;
  int layer_index(const std::string& name) const;   // -1 if absent
  // Layer of a depth below the free surface (clamped to the first/last layer).
  int layer_of_depth(double depth_below_surface) const;
};

// Interaction of two different layers, each key by the mixing rule (ParamSpec::mix) its contact
// term declares in dem/terms/: arithmetic mean of restitution, friction and rolling friction (and
// rolling damping, bond disk scale, contact-radius factor and spreads), geometric mean of surface
// energy and bond stiffnesses, the weaker layer's bond strengths (min). The rolling model and
// damping rule are a's; bonded only when both are (else the bond's keys take their defaults).
InteractionParams mix_interactions(const InteractionParams& a, const InteractionParams& b);

struct SoilBinSetup {
  std::vector<int> layer_material;   // material index of each layer
  int steel = -1;
  TimeStepReport time_step;          // for one particle of d_min per layer (the resolved dt's basis)
};

// Materials, interactions, walls and params from the spec into an empty simulation. Shared by
// building and loading.
SoilBinSetup setup_soil_bin(const SoilBinSpec& spec, Simulation& sim);

struct SoilBinProgress {
  std::string stage;         // "settle deep", ..., "resettle", "relax"
  double time = 0;           // simulated time, s
  long long stage_steps = 0, max_steps = 0;
  double ke_per_particle = 0, threshold = 0;   // J
  std::size_t particles = 0;
};
using SoilBinProgressFn = std::function<void(const SoilBinProgress&)>;

struct SoilStageReport {
  std::string name;
  long long steps = 0;
  double time = 0;             // simulated seconds in this stage
  double ke_per_particle = 0;  // at its end, J
  std::size_t particles = 0;   // at its end
  std::size_t added = 0;       // particles generated at its start
  double wall_seconds = 0;     // the stage's wall-clock time
};

struct SoilLayerReport {
  std::string name, material;
  double top = 0, bottom = 0;      // depth, m
  double moisture = 0;             // %
  std::size_t particles = 0;       // centres in the layer
  double mass = 0;                 // kg
  double bulk_density = 0;         // kg/m^3 = mass / (length width thickness)
  double solid_fraction = 0;       // bulk density / particle density
  double mean_coordination = 0;    // particle-particle contacts per particle of the layer
  std::size_t bonds_broken = 0;    // during the relaxation
  // Volume fraction of solid (100 000 random points) in the layer's interior: one largest
  // diameter away from the side and end walls, the bottom and the free surface -- the packing
  // away from the walls' looser band. 0 when the layer is too thin for that box.
  double solid_fraction_interior = 0;
  // Solid fraction after the trim, before the full (cohesive) parameters are switched on; 0 when
  // not measured.
  double solid_fraction_settled = 0;
};

struct SoilBinReport {
  std::size_t particles = 0, generated = 0, trimmed = 0;
  double diameter_mean = 0, diameter_std = 0, diameter_min = 0, diameter_max = 0;   // resolved, m
  bool coarse_grained = false;
  double dt = 0, rayleigh = 0, stable = 0;
  std::string limiting;
  std::string dt_set_by;               // what chose dt (dem::choose_time_step)
  double settle_threshold = 0;         // J per particle
  double ke_per_particle = 0;          // at the end, J
  double settle_time = 0;              // simulated seconds of all stages
  long long settle_steps = 0;
  std::vector<SoilStageReport> stages;
  double surface_mean_before_trim = 0, surface_min_before_trim = 0;   // m, per-cell highest centre
  std::size_t contacts = 0;
  double mean_coordination = 0;        // 2 contacts / particles
  bool bonds_enabled = false;
  std::size_t bonds_formed = 0, bonds_broken = 0, bonds_active = 0;
  double bonds_per_particle = 0;
  double bond_formation_wall_seconds = 0;
  double max_bond_gap_ratio = 0;       // largest distance/(r_i+r_j) over bonded pairs at formation
  std::size_t bond_rule_pairs = 0;     // pairs the formation rule allows at formation (own count)
  std::size_t layer_mismatches = 0;    // particles whose final depth is outside their layer
  double max_layer_mismatch = 0;       // m, the largest such excursion
  std::vector<SoilLayerReport> layers;
  double wall_seconds = 0;
};

// Builds the bin into `sim` (empty: no particles, materials or walls). `bonds`, when given, must
// be a BondModel constructed on `sim` (seeded by the caller, e.g. with spec.seed); nullptr (or
// spec.form_bonds = false) builds an unbonded bed. Throws SoilBinError when a stage does not
// settle within settle_max_steps or the bed does not reach the surface.
SoilBinReport build_soil_bin(const SoilBinSpec& spec, Simulation& sim, BondModel* bonds,
                             const SoilBinProgressFn& progress = {});

// Per-layer counts, densities (whole layer and interior) and coordination numbers of the current
// state.
std::vector<SoilLayerReport> measure_layers(const SoilBinSpec& spec, const Simulation& sim);

// Installs the soil interactions of the spec (each layer's soil-soil and soil-steel entries, the
// mixed or given cross-layer entries) into a simulation set up by setup_soil_bin(). With
// `settling`, surface energy, static friction and rolling friction are scaled by the spec's
// settle_* factors (the generation stage); without, the full parameters (what setup installs).
// The caller re-prepares an initialised simulation (capture()/restore()).
void install_soil_interactions(const SoilBinSpec& spec, const SoilBinSetup& su, Simulation& sim, bool settling);

// Text "key = value" lines describing the spec. Lines starting with "gen." are generation
// settings (informational); the others describe the physics of the file and must match on load.
std::string soil_bin_spec_summary(const SoilBinSpec& spec);

// State file, kind "soil-bin" (dem/checkpoint.hpp) with an extra section: the spec summary and
// the bond state.
void save_soil_bin(const std::string& path, const Simulation& sim, const BondModel* bonds, const SoilBinSpec& spec);

struct SoilBinFileInfo {
  std::string spec_summary;   // as stored
  bool had_bonds = false;
};
// Sets `sim` (empty) up from `spec`, restores the state and, when `bonds` is given (a BondModel
// on `sim`), the bond state. Refuses (dem::CheckpointError / SoilBinError) a file of another kind
// or version, a bad checksum, or one built with different physics than `spec`, naming the first
// differing key.
SoilBinFileInfo load_soil_bin(const std::string& path, const SoilBinSpec& spec, Simulation& sim, BondModel* bonds);

}  // namespace dem
