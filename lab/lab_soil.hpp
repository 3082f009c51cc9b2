#pragma once
// The soil of a virtual lab test (issue #5 §1): one layer of the soil bin (dem/soil_bin.hpp,
// SoilBinSpec::paper_layer) with the soil bin's size distribution (truncated normal, optional
// coarse-grained mean) and the same generation practice: particles rain in on a jittered
// lattice, settle without cohesion (surface energy x settle_surface_energy_factor, default 0,
// as the soil bin), then the layer's full parameters are switched on.
//
// Everything is SI. Shared by the angle-of-repose test (lab/aor.hpp) and the direct shear test
// (lab/shear.hpp).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/random.hpp"
#include "dem/simulation.hpp"
#include "dem/soil_bin.hpp"

namespace lab {

struct LabError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct LabSoil {
  dem::SoilLayerSpec layer = dem::SoilBinSpec::paper_layer("surface");
  dem::Material steel = dem::SoilBinSpec::paper_defaults().steel;
  // sizes, m (as dem::SoilBinSpec)
  double diameter_mean = 2.5e-3, diameter_std = 0.25e-3, truncation = 2.0;
  double coarse_grain_diameter = 0;
  std::uint64_t seed = 1;
  int threads = 1;
  double dt = 0;                       // s; 0 = min(rayleigh_fraction x Rayleigh, 0.9 x allowed)
  double rayleigh_fraction = 0.15;
  dem::Vec3 gravity = dem::Vec3(0, 0, -9.81);
  double max_impact_velocity = 2.0;    // m/s, Hertz step limit
  double lattice_gap = 0.05;           // lattice spacing d_max (1 + gap)
  double packing_estimate = 0.55;      // settled solid fraction assumed when sizing the fill
  // settling (generation): as the soil bin
  double settle_surface_energy_factor = 0.0;
  double settle_speed = 5e-3;          // m/s: KE threshold 1/2 m_mean settle_speed^2 per particle
  double settle_ke_per_particle = 0;   // J; 0 = from settle_speed
  long long max_stage_steps = 400000;  // cap of every settling stage
  int check_every = 50;

  double mean_diameter() const { return coarse_grain_diameter > 0 ? coarse_grain_diameter : diameter_mean; }
  double std_diameter() const {
    return coarse_grain_diameter > 0 ? diameter_std * coarse_grain_diameter / diameter_mean : diameter_std;
  }
  double min_diameter() const { return mean_diameter() - truncation * std_diameter(); }
  double max_diameter() const { return mean_diameter() + truncation * std_diameter(); }
  double mean_particle_mass() const;
  double ke_threshold() const;         // J per particle
  void validate() const;               // std::invalid_argument naming the field
};

struct LabSetup {
  int soil = -1, steel = -1;           // material indices
  dem::TimeStepReport time_step;
};

// Materials (soil, steel), interactions (soil-soil, soil-steel) and params into an empty sim;
// dt resolved as the soil bin does; the bond limits count only when the test forms bonds.
LabSetup setup_lab(const LabSoil& soil, dem::Simulation& sim, bool forms_bonds);
// Installs soil-soil and soil-steel; `settling` scales the surface energy by the factor. Works on
// an initialised simulation (re-prepared through capture()/restore()).
void install_lab_interactions(const LabSoil& soil, const LabSetup& su, dem::Simulation& sim, bool settling);

// The specimen's random numbers (dem/random.hpp, the lab's own domain) and the truncated-normal
// diameter draw.
class LabRng : public dem::PackingRng {
 public:
  explicit LabRng(std::uint64_t seed) : dem::PackingRng(seed, dem::PackingRng::kLab) {}
};
double draw_diameter(const LabSoil& soil, LabRng& rng);

// Fills a vertical cylinder (axis through (cx, cy), radius R) from z0 upwards with `count`
// particles on a jittered square lattice, centres at least d_max/2 + gap inside R. Returns the
// number added (ids continue from the largest present).
std::size_t fill_cylinder(const LabSoil& soil, const LabSetup& su, dem::Simulation& sim, double cx, double cy,
                          double radius, double z0, std::size_t count, LabRng& rng);
// Number of particles that fill a cylinder of radius R to height h at the packing estimate.
std::size_t particles_for(const LabSoil& soil, double radius, double height);

// Removes the flagged particles from an (initialised or not) simulation, history kept by id.
void remove_particles(dem::Simulation& sim, const std::vector<char>& drop);

struct SettleResult {
  long long steps = 0;
  double time = 0, ke_per_particle = 0;
};
using StepHook = std::function<void(dem::Simulation&)>;   // called before every step
using ProgressHook = std::function<void(const std::string& stage, double t, long long steps)>;
// Steps until at least min_time has passed and KE per particle < threshold; LabError naming the
// stage and the numbers if max_steps pass first or the energy is not finite.
SettleResult settle(dem::Simulation& sim, const std::string& stage, double min_time, double threshold,
                    long long max_steps, int check_every, const StepHook& before_step = {},
                    const ProgressHook& progress = {});

}  // namespace lab
