// patch: an along-track range of stronger or weaker soil (a wheel track across the bin, a wet or
// dry spot). Particles whose centre has x in [x0, x1) and lies less than `depth` below the
// original surface get region materials (diagnosis/effects.hpp, REGIONS) with
//   JKR surface energy   x strength_factor   (acts with and without bonds)
//   static friction      x friction_factor   (acts with and without bonds)
//   bond strengths       x strength_factor   (with bonds: table and every bond inside)
//   bond stiffnesses     x stiffness_factor  (with bonds: table and every bond inside)
// mixed for pairs across the patch's edges; rows with the walls and the tool unchanged. Factors
// below 1 make the patch weaker. The full width of the bin is affected.
#include <cmath>

#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

EffectDef patch_effect() {
  EffectDef d;
  d.name = "patch";
  d.description = "an along-track range of stronger or weaker soil (wheel track, wet spot)";
  d.changes =
      "particles with centre x in [x0, x1) and depth < depth get a copy of their material with surface energy and "
      "bond strengths x strength_factor, static friction x friction_factor, bond stiffnesses x stiffness_factor "
      "(mixed across the patch's edges; wall and tool rows unchanged)";
  d.order = 2;
  d.params = {
      {"x0", "m", 0.2, 0.0, 100.0, false, "start of the patch along travel"},
      {"x1", "m", 0.4, 0.0, 100.0, false, "end of the patch along travel"},
      {"depth", "m", 2.0, 0.0, 2.0, false, "the patch reaches this far below the original surface (2 = whole bin)"},
      {"strength_factor", "-", 0.5, 0.1, 10.0, false, "factor on JKR surface energy and bond strengths in the patch"},
      {"friction_factor", "-", 1.0, 0.3, 3.0, false, "factor on soil-soil static friction in the patch"},
      {"stiffness_factor", "-", 1.0, 0.1, 10.0, false, "factor on bond stiffnesses in the patch (bonds only)"},
  };
  d.check = [](const EffectValues& v) -> std::pair<std::string, std::string> {
    if (!(v.at("x1") > v.at("x0"))) return {"x1", "a position greater than x0"};
    if (!(v.at("depth") > 0)) return {"depth", "a depth > 0 m"};
    return {};
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    const double x0 = v.at("x0"), x1 = v.at("x1"), depth = v.at("depth");
    std::vector<int> cls(s.sim.particles.size(), -1);
    for (std::size_t i = 0; i < cls.size(); ++i) {
      const double x = s.sim.particles.x[i].x();
      if (x >= x0 && x < x1 && effects::depth_of(s.sim, i) < depth) cls[i] = 0;
    }
    effects::ParamScale f;
    f.surface_energy = v.at("strength_factor");
    f.bond_strength = v.at("strength_factor");
    f.static_friction = v.at("friction_factor");
    f.bond_stiffness = v.at("stiffness_factor");
    EffectReport rep;
    const auto r = effects::reclass_particles(s, "patch", cls, {f}, &rep);
    if (r.particles == 0) throw EffectError("no particle centre lies in the patch (x in [x0, x1), depth < depth)");
    rep.add("particles", static_cast<double>(r.particles));
    rep.add("materials_added", static_cast<double>(r.materials_added));
    rep.add("bonds_scaled", static_cast<double>(r.bonds_scaled));
    if (!s.bonds) rep.notes.push_back("no bonds: surface energy and friction scaled; stiffness_factor and the bond strengths have nothing to act on");
    return rep;
  };
  // candidate: placed on the travel range of the strongest draft region, probed on its side
  d.candidate.describe = "an along-track patch of stronger or weaker soil";
  d.candidate.magnitude = "strength_factor";
  d.candidate.none = 1;
  d.candidate.probe = 2;
  d.candidate.rank = 2;
  d.candidate.adapt = [](const Recording& rec, const CandidateOptions&, CandidateSpec& c) {
    c.fixed = {{"depth", 2.0}, {"friction_factor", 1.0}, {"stiffness_factor", 1.0}};
    const double zone = rec.conditions.zone_x1 - rec.conditions.zone_x0;
    c.place = [zone](const Located& L, std::map<std::string, double>& fixed, double& probe) {
      const Region* r = nullptr;
      for (const Region& g : L.force.regions)
        if (!r || std::abs(g.z) > std::abs(r->z)) r = &g;
      if (!r) return std::string("no draft region was located for it to cover");
      if (r->to - r->from >= 0.9 * zone) return std::string("the draft differs over the whole data zone, not over a patch");
      fixed["x0"] = r->from;
      fixed["x1"] = r->to;
      probe = r->mean_residual > 0 ? 2.0 : 0.5;
      return std::string();
    };
  };
  return d;
}

}  // namespace diagnosis
