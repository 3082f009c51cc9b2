// hard_pan: a depth band of stronger, stiffer soil (a plough pan or traffic pan below the
// worked layer). Particles whose centre lies at a depth d in [top, bottom) below the original
// surface (d = -z, DESIGN.md §5) get region materials (diagnosis/effects.hpp, REGIONS) with
//   JKR surface energy   x strength_factor   (acts with and without bonds)
//   static friction      x friction_factor   (acts with and without bonds)
//   bond strengths       x strength_factor   (with bonds: sigma_max, tau_max, table and every bond inside)
//   bond stiffnesses     x stiffness_factor  (with bonds: S_n, S_t, table and every bond inside)
// mixed for the pairs across the band's edges; rows with the walls and the tool unchanged.
// Without bonds (no BondModel) the table's bond constants stay: the stiffness factor has nothing
// to act on (particle elastic constants stay, so the time step is unchanged); the report says
// so. With bonds, stiffer bonds may need a smaller time step: dt is then lowered
// (effects_support.hpp, reprepare) and the report gives the new dt.
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

EffectDef hard_pan_effect() {
  EffectDef d;
  d.name = "hard_pan";
  d.description = "a depth band of stronger, stiffer soil (plough or traffic pan)";
  d.changes =
      "particles with centre depth in [top, bottom) get a copy of their material with surface energy and bond "
      "strengths x strength_factor, static friction x friction_factor, bond stiffnesses x stiffness_factor "
      "(mixed across the band's edges; wall and tool rows unchanged)";
  d.order = 2;
  d.params = {
      {"top", "m", 0.12, 0.0, 2.0, false, "depth of the band's top below the original surface"},
      {"bottom", "m", 0.18, 0.0, 2.0, false, "depth of the band's bottom below the original surface"},
      {"strength_factor", "-", 3.0, 1.0, 20.0, false, "factor on JKR surface energy and bond strengths in the band"},
      {"friction_factor", "-", 1.3, 1.0, 3.0, false, "factor on soil-soil static friction in the band"},
      {"stiffness_factor", "-", 2.0, 1.0, 10.0, false, "factor on bond stiffnesses in the band (bonds only)"},
  };
  d.check = [](const EffectValues& v) -> std::pair<std::string, std::string> {
    if (!(v.at("bottom") > v.at("top"))) return {"bottom", "a depth greater than top"};
    return {};
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    const double top = v.at("top"), bottom = v.at("bottom");
    std::vector<int> cls(s.sim.particles.size(), -1);
    for (std::size_t i = 0; i < cls.size(); ++i) {
      const double dep = effects::depth_of(s.sim, i);
      if (dep >= top && dep < bottom) cls[i] = 0;
    }
    effects::ParamScale f;
    f.surface_energy = v.at("strength_factor");
    f.bond_strength = v.at("strength_factor");
    f.static_friction = v.at("friction_factor");
    f.bond_stiffness = v.at("stiffness_factor");
    EffectReport rep;
    const auto r = effects::reclass_particles(s, "hard_pan", cls, {f}, &rep);
    if (r.particles == 0) throw EffectError("no particle centre lies at a depth in [top, bottom)");
    rep.add("particles", static_cast<double>(r.particles));
    rep.add("materials_added", static_cast<double>(r.materials_added));
    rep.add("bonds_scaled", static_cast<double>(r.bonds_scaled));
    if (!s.bonds) rep.notes.push_back("no bonds: surface energy and friction scaled; stiffness_factor and the bond strengths have nothing to act on");
    return rep;
  };
  // candidate: the deepest case layer the tool reaches (the tool's depth band without layers)
  d.candidate.describe = "a hard pan (a depth band of stronger, stiffer soil)";
  d.candidate.magnitude = "strength_factor";
  d.candidate.none = 1;
  d.candidate.probe = 3;
  d.candidate.rank = 1;
  d.candidate.adapt = [](const Recording&, const CandidateOptions& opt, CandidateSpec& c) {
    double top = 0, bottom = opt.tool_depth;
    double prev = 0;
    for (double b : opt.layer_bottoms) {
      if (prev < opt.tool_depth) { top = prev; bottom = b; }
      prev = b;
    }
    c.fixed = {{"top", top}, {"bottom", bottom}, {"friction_factor", 1.0}, {"stiffness_factor", 1.0}};
  };
  return d;
}

}  // namespace diagnosis
