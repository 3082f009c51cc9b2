#pragma once
// Candidate EFFECTS of the mismatch diagnosis (issue #7; DESIGN.md §3, last paragraph): named,
// small, self-contained changes to the trench model that a case switches on in `[[effects]]`
// (case_io/trench_case.hpp) or `trench-simulation synthesize --effect NAME:param=value,...`.
//
// An effect has a name, a one-line description, its parameters (name, unit, default, inclusive
// lower and upper bound) and an apply step that changes the trench SET-UP after the soil bin is
// built or loaded and before the run (TrenchSetup below): the DEM's materials and interaction
// table, the bonds' per-bond coefficients, the tool's material, the tractor's speed. Apply is
// deterministic (no clock, no global random state: any random draw comes from the effect's own
// seed parameter).
//
// One file per effect (diagnosis/effects/<name>.cpp defines `EffectDef <name>_effect()`, its
// candidate spec for the diagnosis included), listed once in the checked-in table
// diagnosis/effects_registry.cpp: adding an effect is one file and one row there. The registered effects (what each changes exactly is in its file and in
// EffectDef::changes):
//
//   stratification      per-layer contact parameters pulled to / pushed from their thickness-
//                       weighted mean (contrast 0 = the homogeneous model)
//   bond_spread         a spread of bond strength (with bonds: per-bond strengths redrawn; without:
//                       per-particle classes of JKR surface energy)
//   hard_pan            a depth band of stronger, stiffer soil
//   patch               an x-range of stronger or weaker soil (a wheel track, a wet spot)
//   rolling_resistance  rolling friction of every soil contact scaled (particle shape)
//   adhesion            soil-tool JKR surface energy (the tool only; the bin's walls keep theirs)
//   recorded_speed      the tractor's speed: the recorded one instead of the nominal one
//
// ORDER. Effects apply in the order of EffectDef::order (stable among equals), not in the order
// they are listed: stratification (0) rewrites the layers' table rows from the soil-bin spec, so
// it runs before any effect that copies rows into new materials; bond_spread (1) redraws
// strengths from the table before regions scale them; hard_pan and patch (2) and
// rolling_resistance (3) scale what is there; adhesion (4) sets the tool's rows last;
// recorded_speed (5) touches the track only.
//
// REGIONS AND NEW MATERIALS (hard_pan, patch, bond_spread without bonds; helpers in
// diagnosis/effects_support.hpp). The particles of a region get a NEW material, a copy of their
// current material (same density and elastic constants: the time step is unchanged) named
// "<material>/<effect>[#class]", whose interaction with every material is the current entry of
// the original pair with some parameters multiplied by factors. Inside the region the pair gets
// the factors themselves; a pair of a region particle and an outside particle gets them mixed as
// dem::mix_interactions mixes two layers (dem/soil_bin.hpp): surface energy and bond stiffnesses
// by the geometric mean (sqrt f), friction and rolling friction by the arithmetic mean
// ((1 + f)/2), bond strengths by the weaker (min(f, 1)). Rows with the walls' and the tool's
// material are copied unchanged. Bond factors act only where the bin has a BondModel (without
// one the table's bond constants stay: they would only tighten the time-step limits of bonds
// that do not exist); where stiffer bonds need a smaller time step, dt is lowered to 0.9 x the
// allowed fraction of the stable step and the effect's report says so. Every pair of materials keeps an interaction
// (dem::MaterialTable::check_complete), and the simulation is re-prepared (capture/restore: the
// neighbour list and contact history follow the particles by id).
//
// BONDS. Per-bond coefficients are changed through the BondModel's own state
// (serialize / edit / deserialize, diagnosis/effects_support.cpp): the bond state format is
// checked (version 2 and the exact size) and anything else is refused, never guessed.
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "coupling/trench_run.hpp"
#include "diagnosis/candidates.hpp"
#include "dem/simulation.hpp"
#include "dem/soil_bin.hpp"

namespace dem {
class BondModel;
}

namespace diagnosis {

class EffectError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct EffectParam {
  std::string name;
  std::string unit;            // "m", "-", "J/m^2", ...
  double def = 0;              // default
  double lo = 0, hi = 0;       // inclusive bounds
  bool integer = false;        // the value must be a whole number (seeds)
  std::string what;            // one line
};

// What an effect may change: the trench set-up after the bin is ready and before the run.
struct TrenchSetup {
  dem::Simulation& sim;
  dem::BondModel* bonds = nullptr;         // nullptr: the bin has no bonds
  const dem::SoilBinSpec& spec;            // the layers (depth bands), steel name
  coupling::TrenchRunParams& run;          // the track (the tractor's speed)
  int steel = -1;                          // the walls' material
  int tool_material = -1;                  // the tool's material (steel until adhesion splits it off)
};

// What an apply step did, for summary.json and the --reveal file.
struct EffectReport {
  std::vector<std::pair<std::string, double>> numbers;   // e.g. {"particles", 812}
  std::vector<std::string> notes;
  void add(const std::string& key, double v) { numbers.emplace_back(key, v); }
};

using EffectValues = std::map<std::string, double>;

struct EffectDef {
  std::string name;
  std::string description;                 // one line
  std::string changes;                     // exactly what apply changes (documentation)
  std::vector<EffectParam> params;
  int order = 0;                           // application order (see ORDER above)
  // Cross-parameter check on complete values: {} when fine, else {parameter, what was expected}.
  std::function<std::pair<std::string, std::string>(const EffectValues&)> check;
  // Throws EffectError when the set-up does not allow it (e.g. a band with no particle in it).
  std::function<EffectReport(const EffectValues&, TrenchSetup&)> apply;
  // The effect as a candidate of the diagnosis (diagnosis/candidates.hpp): its fitted magnitude,
  // "no effect" value, probe and placement. Empty magnitude: not a candidate.
  CandidateDef candidate;
};

// An effect switched on: its definition and every parameter's value (defaults filled in).
struct Effect {
  const EffectDef* def = nullptr;
  EffectValues values;
  const std::string& name() const { return def->name; }
  double operator[](const std::string& p) const;   // throws EffectError for an unknown parameter
  // "NAME:p=v,p=v" with every parameter in the definition's order, numbers in the shortest form
  // that reads back to the same double: parse_effect(text()) gives the same effect.
  std::string text() const;
};

// The checked-in table (diagnosis/effects_registry.cpp), in registration order.
const std::vector<EffectDef>& effect_registry();
const EffectDef* find_effect(const std::string& name);   // nullptr if not registered
std::string effect_names();                              // "stratification, bond_spread, ..."
const EffectParam* find_param(const EffectDef& d, const std::string& name);
std::string param_names(const EffectDef& d);             // "top, bottom, ..."

// Checks one value against its parameter: "" when fine, else what was expected, e.g.
// "a value in [0, 2] m (depth of the band's top below the surface)".
std::string check_param_value(const EffectParam& p, double v);

// From values already read (the case reader checks each value itself so that its errors carry
// file and line): fills the defaults, checks every value and the cross-parameter rule. Throws
// EffectError "effect 'NAME': parameter 'P': expected ...".
Effect make_effect(const std::string& name, const EffectValues& given);

// The command-line form "NAME" or "NAME:param=value,param=value". Throws EffectError naming the
// argument, the parameter and what was expected.
Effect parse_effect(const std::string& text);

struct AppliedEffect {
  Effect effect;
  EffectReport report;
};
// Applies the effects in EffectDef::order (stable); returns what each did, in applied order.
std::vector<AppliedEffect> apply_effects(const std::vector<Effect>& effects, TrenchSetup& setup);

}  // namespace diagnosis
