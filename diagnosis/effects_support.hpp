#pragma once
// Helpers shared by the effects (diagnosis/effects.hpp): scaled interaction entries, region
// materials, per-bond edits, re-preparing the simulation. Not an interface for other folders.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "dem/material.hpp"
#include "dem/terms/bond_v2.hpp"
#include "dem/types.hpp"
#include "diagnosis/effects.hpp"

namespace diagnosis::effects {

// Multipliers on an interaction entry's parameters (1 = unchanged).
struct ParamScale {
  double surface_energy = 1;     // gamma (JKR)
  double static_friction = 1;    // mu_s
  double rolling_friction = 1;   // mu_r
  double bond_strength = 1;      // sigma_max, tau_max (table and per bond)
  double bond_stiffness = 1;     // S_n, S_t (table and per bond)
  bool identity() const;
};

// A pair of two differently scaled particles, by the rule of dem::mix_interactions: geometric
// mean of surface energy and bond stiffness, arithmetic mean of the frictions, the weaker
// (min) bond strength.
ParamScale mix_scales(const ParamScale& a, const ParamScale& b);

// The entry with the factors applied.
dem::InteractionParams scaled(dem::InteractionParams p, const ParamScale& s);

// A soil material: any material other than the walls' and the tool's.
bool is_soil_material(const TrenchSetup& s, int m);

// A new material, a copy of `src` named `name` (or name#2, name#3, ... when taken). Returns its
// index. Interactions are the caller's.
int add_material_copy(dem::MaterialTable& t, int src, const std::string& name);

struct ReclassResult {
  std::size_t particles = 0;        // particles given a new material
  std::size_t materials_added = 0;
  std::size_t bonds_scaled = 0;     // bonds whose coefficients changed
};
// Region materials (diagnosis/effects.hpp, REGIONS). cls[i] (by current particle index) is -1 for
// a particle left alone or the class k of scales[k] for one that gets a new material: a copy of
// its current material named "<material>/<tag>" (with "#k" when there are several classes).
// Soil-soil entries get the class factors (mixed between classes or with unchanged particles),
// rows with the walls' and the tool's material are copied unchanged; bonds of reclassed particles
// get the mixed factors on their strengths and stiffnesses. Without a BondModel (an unbonded bin)
// the bond factors are ignored: the table's bond constants stay as they are (they would only
// change the time-step limits of bonds that do not exist). Re-prepares the simulation (and the
// time step, see reprepare) with `report`.
ReclassResult reclass_particles(TrenchSetup& s, const std::string& tag, const std::vector<int>& cls,
                                std::vector<ParamScale> scales, EffectReport* report = nullptr);

// One bond as seen by edit_bonds.
struct BondView {
  dem::Id a = 0, b = 0;    // particle ids
  int ia = -1, ib = -1;    // current particle indices (-1: the particle is gone)
  bool active = false;
};
// Calls edit for every bond in the BondModel's order (sorted by ids); edit changes the per-bond
// coefficients and returns true when it did. The edited state is loaded back into the model.
// Throws EffectError for a bond state of a format this code does not know. Returns the number
// of bonds edited.
std::size_t edit_bonds(TrenchSetup& s, const std::function<bool(const BondView&, dem::terms::BondCoeffs&)>& edit);

// After the materials or the particles' material indices changed: re-prepare an initialised
// simulation (capture/restore: time-step check, JKR reach, neighbour list by ids). When the new
// table needs a smaller step (stiffer bonds: dem/timestep.hpp's limits) than sim.params.dt within
// time_step_fraction, dt is lowered to 0.9 x time_step_fraction x the stable step (the rule of
// dem::setup_soil_bin) and the report (when given) says so ("dt_before_s", "dt_s" and a note).
void reprepare(dem::Simulation& sim, EffectReport* report = nullptr);

// Depth below the original surface of particle i's centre (z = 0 is the surface, DESIGN.md §5).
double depth_of(const dem::Simulation& sim, std::size_t i);

// Uniform double in [0, 1) from the top 53 bits of one 64-bit draw (platform independent).
double uniform53(unsigned long long bits);

}  // namespace diagnosis::effects
