// The soil bin's cross-layer mixing and written summary, both driven by the contact terms'
// declarations (dem/terms/), held to the hand-written forms they replaced.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "common/text.hpp"
#include "dem/soil_bin.hpp"

using namespace dem;

namespace {

// The mixing rule as it was written by hand before the terms declared it.
InteractionParams mix_by_hand(const InteractionParams& a, const InteractionParams& b) {
  auto am = [](double x, double y) { return 0.5 * (x + y); };
  auto gm = [](double x, double y) { return std::sqrt(x * y); };
  InteractionParams p = a;
  p.restitution = am(a.restitution, b.restitution);
  p.static_friction = am(a.static_friction, b.static_friction);
  p.rolling_friction = am(a.rolling_friction, b.rolling_friction);
  p.rolling_damping = am(a.rolling_damping, b.rolling_damping);
  p.surface_energy = gm(a.surface_energy, b.surface_energy);
  p.bond.enabled = a.bond.enabled && b.bond.enabled;
  if (p.bond.enabled) {
    p.bond.normal_stiffness = gm(a.bond.normal_stiffness, b.bond.normal_stiffness);
    p.bond.shear_stiffness = gm(a.bond.shear_stiffness, b.bond.shear_stiffness);
    p.bond.normal_strength = std::min(a.bond.normal_strength, b.bond.normal_strength);
    p.bond.shear_strength = std::min(a.bond.shear_strength, b.bond.shear_strength);
    p.bond.disk_scale = am(a.bond.disk_scale, b.bond.disk_scale);
    p.bond.contact_radius_factor = am(a.bond.contact_radius_factor, b.bond.contact_radius_factor);
    p.bond.break_on_separation = a.bond.break_on_separation && b.bond.break_on_separation;
    p.bond.stiffness_spread = am(a.bond.stiffness_spread, b.bond.stiffness_spread);
    p.bond.strength_spread = am(a.bond.strength_spread, b.bond.strength_spread);
  } else {
    p.bond = BondParams{};
  }
  return p;
}

// Exact equality of every field (the bit-identity of the default case rests on it).
void check_same(const InteractionParams& x, const InteractionParams& y) {
  CHECK(x.restitution == y.restitution);
  CHECK(x.static_friction == y.static_friction);
  CHECK(x.rolling_friction == y.rolling_friction);
  CHECK(x.rolling_model == y.rolling_model);
  CHECK(x.rolling_damping == y.rolling_damping);
  CHECK(x.surface_energy == y.surface_energy);
  CHECK(x.damping_rule == y.damping_rule);
  CHECK(x.bond.enabled == y.bond.enabled);
  CHECK(x.bond.normal_stiffness == y.bond.normal_stiffness);
  CHECK(x.bond.shear_stiffness == y.bond.shear_stiffness);
  CHECK(x.bond.normal_strength == y.bond.normal_strength);
  CHECK(x.bond.shear_strength == y.bond.shear_strength);
  CHECK(x.bond.disk_scale == y.bond.disk_scale);
  CHECK(x.bond.contact_radius_factor == y.bond.contact_radius_factor);
  CHECK(x.bond.break_on_separation == y.bond.break_on_separation);
  CHECK(x.bond.stiffness_spread == y.bond.stiffness_spread);
  CHECK(x.bond.strength_spread == y.bond.strength_spread);
}

// The summary lines of one interaction as they were written by hand.
std::string summary_by_hand(const std::string& key, const InteractionParams& p) {
  auto fmt = [](double v) { return trench::text::fmt(v, 17); };
  std::ostringstream os;
  os << key << ".restitution = " << fmt(p.restitution) << "\n";
  os << key << ".static_friction = " << fmt(p.static_friction) << "\n";
  os << key << ".rolling_friction = " << fmt(p.rolling_friction) << "\n";
  os << key << ".rolling_model = " << to_string(p.rolling_model) << "\n";
  os << key << ".rolling_damping = " << fmt(p.rolling_damping) << "\n";
  os << key << ".surface_energy = " << fmt(p.surface_energy) << "\n";
  os << key << ".damping_model = " << (p.damping_rule == DampingRule::Edem ? "edem" : "exact") << "\n";
  os << key << ".bond = " << (p.bond.enabled ? "true" : "false") << "\n";
  if (p.bond.enabled) {
    const BondParams& b = p.bond;
    os << key << ".bond_normal_stiffness = " << fmt(b.normal_stiffness) << "\n";
    os << key << ".bond_shear_stiffness = " << fmt(b.shear_stiffness) << "\n";
    os << key << ".bond_normal_strength = " << fmt(b.normal_strength) << "\n";
    os << key << ".bond_shear_strength = " << fmt(b.shear_strength) << "\n";
    os << key << ".bond_disk_scale = " << fmt(b.disk_scale) << "\n";
    os << key << ".bond_contact_radius_factor = " << fmt(b.contact_radius_factor) << "\n";
    os << key << ".bond_break_on_separation = " << (b.break_on_separation ? "true" : "false") << "\n";
    os << key << ".bond_stiffness_spread = " << fmt(b.stiffness_spread) << "\n";
    os << key << ".bond_strength_spread = " << fmt(b.strength_spread) << "\n";
  }
  return os.str();
}

}  // namespace

TEST_CASE("soil bin terms: the declared mixing rules give the hand-written mix exactly", "[soil_bin][terms]") {
  const SoilBinSpec s = SoilBinSpec::paper_defaults();
  for (std::size_t a = 0; a < s.layers.size(); ++a)
    for (std::size_t b = 0; b < s.layers.size(); ++b) {
      INFO(a << " " << b);
      check_same(mix_interactions(s.layers[a].soil_soil, s.layers[b].soil_soil),
                 mix_by_hand(s.layers[a].soil_soil, s.layers[b].soil_soil));
    }
  // one layer unbonded, different models and spreads: the bond's keys go back to their defaults
  InteractionParams x = s.layers[0].soil_soil, y = s.layers[2].soil_soil;
  y.bond.enabled = false;
  x.rolling_model = RollingModel::ElasticPlastic;
  x.damping_rule = DampingRule::Edem;
  x.bond.stiffness_spread = 0.3;
  x.bond.break_on_separation = false;
  const InteractionParams m = mix_interactions(x, y);
  check_same(m, mix_by_hand(x, y));
  CHECK_FALSE(m.bond.enabled);
  CHECK(m.bond.normal_stiffness == 0);
  CHECK(m.bond.break_on_separation);   // BondParams' default
  check_same(mix_interactions(y, x), mix_by_hand(y, x));
  CHECK(mix_interactions(y, x).rolling_model == y.rolling_model);   // the first layer's model
}

TEST_CASE("soil bin terms: the summary writes the keys it always wrote, in their order", "[soil_bin][terms]") {
  SoilBinSpec s = SoilBinSpec::paper_defaults();
  s.layers[1].soil_steel.rolling_model = RollingModel::None;
  s.layers[2].soil_soil.bond.break_on_separation = false;
  s.layers[2].soil_soil.damping_rule = DampingRule::Edem;
  s.cross.push_back({s.layers[0].name, s.layers[2].name, mix_interactions(s.layers[0].soil_soil, s.layers[1].soil_steel)});
  std::string expect;
  for (std::size_t k = 0; k < s.layers.size(); ++k) {
    const std::string key = "layers." + std::to_string(k);
    expect = summary_by_hand(key + ".soil_soil", s.layers[k].soil_soil) + summary_by_hand(key + ".soil_steel", s.layers[k].soil_steel);
    INFO(expect);
    CHECK(soil_bin_spec_summary(s).find(expect) != std::string::npos);
  }
  const std::string cross = summary_by_hand("cross." + s.layers[0].name + "-" + s.layers[2].name, s.cross[0].params);
  CHECK_FALSE(s.cross[0].params.bond.enabled);
  CHECK(soil_bin_spec_summary(s).find(cross + "gravity = ") != std::string::npos);
}
