#include "diagnosis/effects_synth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "diagnosis/effects_support.hpp"

namespace diagnosis {

double NormalSource::next() {
  if (have_) {
    have_ = false;
    return spare_;
  }
  const double u1 = 1.0 - effects::uniform53(rng_());   // (0, 1]: the log is finite
  const double u2 = effects::uniform53(rng_());
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  have_ = true;
  return r * std::cos(a);
}

void add_measurement_noise(Recording& rec, double force_sd, double profile_sd, std::uint64_t seed) {
  if (!(force_sd >= 0) || !(profile_sd >= 0) || !std::isfinite(force_sd) || !std::isfinite(profile_sd))
    throw RecordingError("measurement noise: the standard deviations must be finite and >= 0");
  NormalSource g(seed);
  for (std::size_t i = 0; i < rec.force.size(); ++i) {
    rec.force.fx[i] += force_sd * g.next();
    rec.force.fz[i] += force_sd * g.next();
  }
  for (auto& p : rec.profiles)
    for (double& z : p.z) z += profile_sd * g.next();
  rec.conditions.noise_force.reset();
  rec.conditions.noise_profile.reset();
  if (force_sd > 0) rec.conditions.noise_force = force_sd;
  if (profile_sd > 0) rec.conditions.noise_profile = profile_sd;
}

Recording recording_from_trench(const coupling::TrenchRun& run, const coupling::TrenchResults& res, double nominal_speed,
                                const std::string& name, const std::string& source) {
  Recording rec;
  Conditions& c = rec.conditions;
  c.name = name;
  c.source = source;
  c.depth = run.params().depth;
  c.nominal_speed = nominal_speed;
  c.bin_length = run.bin().length;
  c.zone_x0 = res.zone_x0;
  c.zone_x1 = res.zone_x1;
  const double g = -run.simulation().params.gravity.z();
  const double m = res.tool_mass;
  const double t0 = run.start_time();
  std::vector<double> speed;
  double xmax = -INFINITY, tlast = -INFINITY;
  for (const auto& s : run.trace()) {
    const double t = s.t - t0;
    if (!(t > tlast)) continue;   // strictly increasing times
    tlast = t;
    xmax = std::max(xmax, s.tool_x);
    rec.force.x.push_back(xmax);
    rec.force.t.push_back(t);
    rec.force.fx.push_back(s.sensor.x());
    rec.force.fz.push_back(m * g - s.sensor.z());
    speed.push_back(run.profile().velocity(s.t));
  }
  rec.force.speed = std::move(speed);
  std::vector<const coupling::StationResult*> st;
  for (const auto& s : res.stations) st.push_back(&s);
  std::stable_sort(st.begin(), st.end(), [](auto* a, auto* b) { return a->after.station_x < b->after.station_x; });
  for (const auto* s : st) {
    StationProfile p;
    p.station_x = s->after.station_x;
    for (std::size_t i = 0; i < s->after.y.size(); ++i) {
      if (!std::isfinite(s->after.z[i])) continue;
      p.y.push_back(s->after.y[i]);
      p.z.push_back(s->after.z[i]);
    }
    if (p.y.size() < 2) {
      char b[160];
      std::snprintf(b, sizeof b, "synthetic recording: station x = %.4f m has %zu profile points (at least 2 expected)",
                    p.station_x, p.y.size());
      throw RecordingError(b);
    }
    c.stations.push_back(p.station_x);
    rec.profiles.push_back(std::move(p));
  }
  return rec;
}

}  // namespace diagnosis
