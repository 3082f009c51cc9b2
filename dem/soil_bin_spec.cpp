// The soil bin's specification (split from soil_bin.cpp, issue #22): the paper's layers and bin,
// the derived particle sizes, the checks of a spec and the mixing of two layers' interactions.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/text.hpp"
#include "dem/soil_bin.hpp"
#include "dem/terms/registry.hpp"

namespace dem {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("soil_bin." + what); }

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
      bad(w + ".top: layers must be contiguous from the surface down (expected top = " + trench::text::fmt(expect_top, 17) + ")");
    if (k + 1 == layers.size() && std::abs(L.bottom - depth) > 1e-12)
      bad(w + ".bottom: the deepest layer must end at the bin depth " + trench::text::fmt(depth, 17) + " m");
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
    if (const terms::ParamSpec* sw = terms::switch_of(&t); sw && sw->get(p) == 0)
      for (const auto& s : t.params)
        if (!s.material()) s.set(p, s.def);
  return p;
}

}  // namespace dem
