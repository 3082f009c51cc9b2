// adhesion: soil-tool adhesion, the JKR surface energy gamma of every soil-steel pair on the TOOL
// (paper convention, DESIGN.md §5: work of adhesion 2 gamma, pull-off force 3 pi gamma R*; the
// paper gives no soil-steel adhesion, Table 7, so the base has gamma = 0 there).
// The tool gets its own material: a copy of the walls' steel named "steel_tool" (same density
// and elastic constants) whose rows copy steel's, and TrenchSetup::tool_material points to it;
// then every soil material's row with it gets surface_energy = gamma. The bin's walls keep
// steel's rows. Limitation: the tool contact reaches beyond touching only as far as the
// simulation's adhesion margin, which the particle and wall pairs set; a gamma above the soil's
// largest surface energy is cut at that reach (the report notes it).
#include <algorithm>

#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

EffectDef adhesion_effect() {
  EffectDef d;
  d.name = "adhesion";
  d.description = "soil-tool adhesion: JKR surface energy of the soil-steel pairs on the tool";
  d.changes =
      "the tool gets its own copy of the steel material (steel_tool); its rows with every soil material get "
      "surface_energy = surface_energy; walls unchanged";
  d.order = 4;
  d.params = {
      {"surface_energy", "J/m^2", 2.0, 0.0, 30.0, false, "JKR surface energy gamma of soil on the tool"},
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    dem::MaterialTable& T = s.sim.materials;
    const double gamma = v.at("surface_energy");
    EffectReport rep;
    if (s.tool_material < 0) throw EffectError("the set-up has no tool material");
    if (s.tool_material == s.steel) {
      const int src = s.steel;
      const int tool = effects::add_material_copy(T, src, T.material(src).name + "_tool");
      for (int b = 0; b < T.size(); ++b) {
        const int ob = b == tool ? src : b;
        if (T.has_interaction(src, ob)) T.set_interaction(tool, b, T.interaction(src, ob));
      }
      s.tool_material = tool;
      rep.add("materials_added", 1);
    }
    double soil_gamma_max = 0;
    int rows = 0;
    for (int m = 0; m < T.size(); ++m) {
      if (!effects::is_soil_material(s, m)) continue;
      if (T.has_interaction(m, m)) soil_gamma_max = std::max(soil_gamma_max, T.interaction(m, m).surface_energy);
      if (!T.has_interaction(m, s.tool_material)) continue;
      dem::InteractionParams p = T.interaction(m, s.tool_material);
      p.surface_energy = gamma;
      T.set_interaction(m, s.tool_material, p);
      ++rows;
    }
    if (rows == 0) throw EffectError("no soil material has an interaction with the tool");
    rep.add("soil_tool_rows", rows);
    rep.add("surface_energy_J_m2", gamma);
    if (gamma > soil_gamma_max)
      rep.notes.push_back("surface energy above the soil's largest soil-soil value: the tool's adhesion reach is the "
                          "simulation's adhesion margin set by the particle pairs");
    effects::reprepare(s.sim, &rep);
    return rep;
  };
  d.candidate.describe = "soil-tool adhesion (JKR surface energy of soil on steel)";
  d.candidate.magnitude = "surface_energy";
  d.candidate.none = 0;
  d.candidate.probe = 5;
  d.candidate.rank = 0;
  return d;
}

}  // namespace diagnosis
