// rolling_resistance: a changed rolling resistance, the usual DEM stand-in for particle shape
// (angular grains roll less; Wensrich & Katterfeld 2012, Powder Technol. 217, 409-417). Every
// interaction entry that involves a soil material -- soil-soil (within and across layers and
// region materials), soil-wall and soil-tool -- gets rolling_friction x factor (the rolling model
// stays; an entry with mu_r = 0 stays without rolling resistance). Nothing else changes.
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

EffectDef rolling_resistance_effect() {
  EffectDef d;
  d.name = "rolling_resistance";
  d.description = "rolling friction of every soil contact scaled (particle shape)";
  d.changes = "rolling_friction x factor in every interaction entry that involves a soil material";
  d.order = 3;
  d.params = {
      {"factor", "-", 1.5, 0.0, 5.0, false, "factor on the rolling friction coefficient mu_r"},
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    dem::MaterialTable& T = s.sim.materials;
    const double f = v.at("factor");
    int rows = 0;
    for (int a = 0; a < T.size(); ++a)
      for (int b = a; b < T.size(); ++b) {
        if (!effects::is_soil_material(s, a) && !effects::is_soil_material(s, b)) continue;
        if (!T.has_interaction(a, b)) continue;
        dem::InteractionParams p = T.interaction(a, b);
        p.rolling_friction *= f;
        T.set_interaction(a, b, p);
        ++rows;
      }
    EffectReport rep;
    rep.add("entries", rows);
    effects::reprepare(s.sim, &rep);
    return rep;
  };
  d.candidate.describe = "a changed rolling resistance (particle shape)";
  d.candidate.magnitude = "factor";
  d.candidate.none = 1;
  d.candidate.probe = 1.5;
  d.candidate.rank = 4;
  return d;
}

}  // namespace diagnosis
