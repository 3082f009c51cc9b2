// stratification: the homogeneous model versus per-layer parameters. Each contact parameter x_L
// of layer L is replaced by
//   x_L' = mean + contrast (x_L - mean),   mean = sum_L t_L x_L / sum_L t_L   (t_L the thickness)
// so contrast = 0 is the homogeneous model (every layer the thickness-weighted mean), 1 the case's
// layers unchanged, > 1 a stronger contrast than the case's. Parameters: soil-soil surface energy,
// static friction, rolling friction and the four Bonding V2 constants (S_n, S_t, sigma_max,
// tau_max; with bonds only), and soil-steel surface energy, static friction and rolling friction; a value that
// would fall below zero is clamped to 0 (bond constants to 1 % of their mean, they must stay
// > 0). Given cross-layer entries ([[soil_bin.cross_layers]]) are blended toward the soil-soil
// mean the same way; the other cross-layer pairs follow the mixing rule of the blended layers.
// The layers' table rows are reinstalled from the blended spec (dem::install_soil_interactions);
// every bond's per-bond S_n, S_t, sigma_max, tau_max are multiplied by the ratio of the new to
// the old table value of its pair (its own spread factor kept). Particle densities, sizes and
// elastic constants stay (the bed was settled with them). Runs first (order 0): it rewrites the
// layers' rows from the spec, so a second stratification replaces the first.
#include <algorithm>
#include <map>

#include "dem/bonds.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

namespace {

struct Blend {
  double c;
  double operator()(double x, double mean, double floor) const { return std::max(floor, mean + c * (x - mean)); }
};

}  // namespace

EffectDef stratification_effect() {
  EffectDef d;
  d.name = "stratification";
  d.description = "per-layer contact parameters versus the homogeneous model (contrast 0 = homogeneous)";
  d.changes =
      "every layer's soil-soil and soil-steel surface energy, frictions and bond constants x_L -> mean + contrast "
      "(x_L - mean), thickness-weighted mean; table rows reinstalled, per-bond constants rescaled";
  d.order = 0;
  d.params = {
      {"contrast", "-", 0.0, 0.0, 3.0, false, "layer contrast: 0 homogeneous, 1 the case's layers, > 1 stronger"},
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    const dem::SoilBinSpec& spec = s.spec;
    dem::MaterialTable& T = s.sim.materials;
    const Blend blend{v.at("contrast")};
    if (spec.layers.empty()) throw EffectError("the soil bin has no layers");
    dem::SoilBinSetup su;
    for (const auto& L : spec.layers) {
      const int m = T.find(L.soil.name);
      if (m < 0) throw EffectError("layer material '" + L.soil.name + "' is not in the simulation");
      su.layer_material.push_back(m);
    }
    su.steel = T.find(spec.steel.name);
    if (su.steel < 0) throw EffectError("no '" + spec.steel.name + "' material in the simulation");
    if (T.size() != static_cast<int>(spec.layers.size()) + 1)
      throw EffectError("the simulation has materials beyond the layers and steel (stratification must come first)");

    // thickness-weighted means
    double W = 0;
    dem::InteractionParams mss{}, mst{};
    mss.surface_energy = mss.static_friction = mss.rolling_friction = 0;
    mst.surface_energy = mst.static_friction = mst.rolling_friction = 0;
    mss.bond.normal_stiffness = mss.bond.shear_stiffness = mss.bond.normal_strength = mss.bond.shear_strength = 0;
    for (const auto& L : spec.layers) {
      const double w = L.bottom - L.top;
      W += w;
      mss.surface_energy += w * L.soil_soil.surface_energy;
      mss.static_friction += w * L.soil_soil.static_friction;
      mss.rolling_friction += w * L.soil_soil.rolling_friction;
      mss.bond.normal_stiffness += w * L.soil_soil.bond.normal_stiffness;
      mss.bond.shear_stiffness += w * L.soil_soil.bond.shear_stiffness;
      mss.bond.normal_strength += w * L.soil_soil.bond.normal_strength;
      mss.bond.shear_strength += w * L.soil_soil.bond.shear_strength;
      mst.surface_energy += w * L.soil_steel.surface_energy;
      mst.static_friction += w * L.soil_steel.static_friction;
      mst.rolling_friction += w * L.soil_steel.rolling_friction;
    }
    if (!(W > 0)) throw EffectError("the layers have no thickness");
    for (double* x : {&mss.surface_energy, &mss.static_friction, &mss.rolling_friction, &mss.bond.normal_stiffness,
                      &mss.bond.shear_stiffness, &mss.bond.normal_strength, &mss.bond.shear_strength,
                      &mst.surface_energy, &mst.static_friction, &mst.rolling_friction})
      *x /= W;
    auto blend_soil = [&](dem::InteractionParams p) {
      p.surface_energy = blend(p.surface_energy, mss.surface_energy, 0);
      p.static_friction = blend(p.static_friction, mss.static_friction, 0);
      p.rolling_friction = blend(p.rolling_friction, mss.rolling_friction, 0);
      if (p.bond.enabled && s.bonds) {   // without bonds the table's bond constants stay
        p.bond.normal_stiffness = blend(p.bond.normal_stiffness, mss.bond.normal_stiffness, 0.01 * mss.bond.normal_stiffness);
        p.bond.shear_stiffness = blend(p.bond.shear_stiffness, mss.bond.shear_stiffness, 0.01 * mss.bond.shear_stiffness);
        p.bond.normal_strength = blend(p.bond.normal_strength, mss.bond.normal_strength, 0.01 * mss.bond.normal_strength);
        p.bond.shear_strength = blend(p.bond.shear_strength, mss.bond.shear_strength, 0.01 * mss.bond.shear_strength);
      }
      return p;
    };
    dem::SoilBinSpec sp = spec;
    for (auto& L : sp.layers) {
      L.soil_soil = blend_soil(L.soil_soil);
      L.soil_steel.surface_energy = blend(L.soil_steel.surface_energy, mst.surface_energy, 0);
      L.soil_steel.static_friction = blend(L.soil_steel.static_friction, mst.static_friction, 0);
      L.soil_steel.rolling_friction = blend(L.soil_steel.rolling_friction, mst.rolling_friction, 0);
    }
    for (auto& c : sp.cross) c.params = blend_soil(c.params);

    std::map<std::pair<int, int>, dem::BondParams> old_bond;
    for (int a = 0; a < T.size(); ++a)
      for (int b = 0; b < T.size(); ++b)
        if (T.has_interaction(a, b)) old_bond[{a, b}] = T.interaction(a, b).bond;
    dem::install_soil_interactions(sp, su, s.sim, false);

    const dem::ParticleStore& P = s.sim.particles;
    auto ratio = [](double now, double before) { return before > 0 ? now / before : 1.0; };
    const std::size_t nb = effects::edit_bonds(s, [&](const effects::BondView& b, dem::terms::BondCoeffs& c) {
      if (!b.active || b.ia < 0 || b.ib < 0) return false;
      const int ma = P.material[b.ia], mb = P.material[b.ib];
      const dem::BondParams& o = old_bond.at({ma, mb});
      const dem::BondParams& n = T.interaction(ma, mb).bond;
      c.Sn *= ratio(n.normal_stiffness, o.normal_stiffness);
      c.St *= ratio(n.shear_stiffness, o.shear_stiffness);
      c.sigma_max *= ratio(n.normal_strength, o.normal_strength);
      c.tau_max *= ratio(n.shear_strength, o.shear_strength);
      return true;
    });
    EffectReport rep;
    effects::reprepare(s.sim, &rep);
    for (const auto& L : sp.layers) {
      rep.add(L.name + ".surface_energy_J_m2", L.soil_soil.surface_energy);
      rep.add(L.name + ".static_friction", L.soil_soil.static_friction);
      rep.add(L.name + ".rolling_friction", L.soil_soil.rolling_friction);
      rep.add(L.name + ".steel_static_friction", L.soil_steel.static_friction);
    }
    rep.add("bonds_rescaled", static_cast<double>(nb));
    return rep;
  };
  d.candidate.describe = "the layering itself (per-layer parameters against their mean)";
  d.candidate.magnitude = "contrast";
  d.candidate.none = 1;
  d.candidate.probe = 0;
  d.candidate.rank = 3;
  return d;
}

}  // namespace diagnosis
