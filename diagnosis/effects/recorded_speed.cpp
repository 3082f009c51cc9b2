// recorded_speed: the tractor's speed as recorded instead of the nominal one. The field speed of
// the track (coupling::TrenchRunParams::field_speed, the hold speed of coupling::SpeedProfile)
// becomes speed_factor x the nominal speed; the acceleration, hold and deceleration DISTANCES
// stay, so the data zone covers the same travel (its duration scales by 1 / speed_factor, and the
// acceleration by speed_factor^2). The nominal speed stays what the case says (a recording made
// from such a run still states the nominal speed).
// Limitation: coupling::SpeedProfile is analytic (accelerate, hold, decelerate), so a speed that
// varies along the data zone (a recorded speed-vs-x table) cannot be followed yet; the factor is
// the recorded mean over the zone (for the same travel time: the harmonic mean of v(x)).
#include "diagnosis/effects.hpp"

namespace diagnosis {

EffectDef recorded_speed_effect() {
  EffectDef d;
  d.name = "recorded_speed";
  d.description = "the recorded tractor speed instead of the nominal one";
  d.changes = "field_speed of the track = speed_factor x nominal; zone distances unchanged";
  d.order = 5;
  d.params = {
      {"speed_factor", "-", 0.92, 0.5, 1.5, false, "recorded speed over the nominal speed, in the data zone"},
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    EffectReport rep;
    const double nominal = s.run.field_speed;
    s.run.field_speed = v.at("speed_factor") * nominal;
    rep.add("nominal_speed_m_s", nominal);
    rep.add("speed_m_s", s.run.field_speed);
    return rep;
  };
  return d;
}

}  // namespace diagnosis
