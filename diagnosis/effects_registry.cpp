// The checked-in table of candidate effects (diagnosis/effects.hpp). Adding an effect: one file
// diagnosis/effects/<name>.cpp defining `EffectDef <name>_effect()` (its candidate spec for the
// diagnosis included, EffectDef::candidate; diagnosis/CMakeLists.txt finds the file by a glob),
// and one row here (the declaration and the table entry).
#include "diagnosis/effects.hpp"

namespace diagnosis {

EffectDef stratification_effect();       // effects/stratification.cpp
EffectDef bond_spread_effect();          // effects/bond_spread.cpp
EffectDef hard_pan_effect();             // effects/hard_pan.cpp
EffectDef patch_effect();                // effects/patch.cpp
EffectDef rolling_resistance_effect();   // effects/rolling_resistance.cpp
EffectDef adhesion_effect();             // effects/adhesion.cpp
EffectDef recorded_speed_effect();       // effects/recorded_speed.cpp

const std::vector<EffectDef>& effect_registry() {
  static const std::vector<EffectDef> table = {
      stratification_effect(),
      bond_spread_effect(),
      hard_pan_effect(),
      patch_effect(),
      rolling_resistance_effect(),
      adhesion_effect(),
      recorded_speed_effect(),
  };
  return table;
}

}  // namespace diagnosis
