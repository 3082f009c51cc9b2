// recorded_speed: the tractor's speed as recorded instead of the nominal one. The field speed of
// the track (coupling::TrenchRunParams::field_speed, the hold speed of coupling::SpeedProfile)
// becomes speed_factor x the nominal speed; the acceleration, hold and deceleration DISTANCES
// stay, so the data zone covers the same travel (its duration scales by 1 / speed_factor, and the
// acceleration by speed_factor^2). The nominal speed stays what the case says (a recording made
// from such a run still states the nominal speed).
// Limitation: coupling::SpeedProfile is analytic (accelerate, hold, decelerate), so a speed that
// varies along the data zone (a recorded speed-vs-x table) cannot be followed yet; the factor is
// the recorded mean over the zone (for the same travel time: the harmonic mean of v(x)).
#include <cmath>
#include <cstdio>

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
  // candidate: probed at the recorded mean speed over the nominal one in the data zone, and
  // pointed to by the recording itself when that ratio is off 1 by 1 % or more
  d.candidate.describe = "the recorded tractor speed instead of the nominal one";
  d.candidate.magnitude = "speed_factor";
  d.candidate.none = 1;
  d.candidate.probe = 1;
  d.candidate.rank = 5;
  d.candidate.adapt = [](const Recording& rec, const CandidateOptions&, CandidateSpec& c) {
    double mean = 0;
    int n = 0;
    if (rec.force.speed)
      for (std::size_t k = 0; k < rec.force.size(); ++k)
        if (rec.force.x[k] >= rec.conditions.zone_x0 && rec.force.x[k] <= rec.conditions.zone_x1) {
          mean += (*rec.force.speed)[k];
          ++n;
        }
    const double ratio = n > 0 ? mean / n / rec.conditions.nominal_speed : 1.0;
    c.probe = ratio;
    if (n > 0 && std::abs(ratio - 1) >= 0.01) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "the recorded speed averages %.3g x the nominal one in the data zone", ratio);
      c.evidence = buf;
    }
    c.place = [n, ratio](const Located&, std::map<std::string, double>&, double& probe) {
      if (n == 0) return std::string("the recording has no speed column");
      if (std::abs(ratio - 1) < 1e-3) return std::string("the recorded speed is the nominal one");
      probe = ratio;
      return std::string();
    };
  };
  return d;
}

}  // namespace diagnosis
