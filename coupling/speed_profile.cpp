#include "coupling/speed_profile.hpp"

#include <cmath>
#include <stdexcept>

namespace coupling {

SpeedProfile::SpeedProfile(const SpeedProfileParams& p) : p_(p) {
  auto bad = [](const char* what) { throw std::invalid_argument(std::string("speed profile: ") + what); };
  if (!std::isfinite(p.field_speed) || p.field_speed < 0) bad("field_speed must be finite and >= 0 m/s");
  if (!std::isfinite(p.start_time)) bad("start_time must be finite");
  if (!(std::isfinite(p.hold_distance) && p.hold_distance >= 0)) bad("hold_distance must be >= 0 m");
  if (p.field_speed == 0) {
    p_.accel_distance = p_.hold_distance = p_.decel_distance = 0;
    t1_ = t2_ = t3_ = p.start_time;
    return;
  }
  if (!(std::isfinite(p.accel_distance) && p.accel_distance > 0)) bad("accel_distance must be > 0 m");
  if (!(std::isfinite(p.decel_distance) && p.decel_distance > 0)) bad("decel_distance must be > 0 m");
  const double V = p.field_speed;
  a_ = V * V / (2 * p.accel_distance);
  d_ = V * V / (2 * p.decel_distance);
  t1_ = p.start_time + V / a_;
  t2_ = t1_ + p.hold_distance / V;
  t3_ = t2_ + V / d_;
}

SpeedProfile SpeedProfile::scaled_to_bin(double L, double V, double fa, double fh, double fd, double t0) {
  if (!(std::isfinite(L) && L > 0)) throw std::invalid_argument("speed profile: bin length must be > 0 m");
  SpeedProfileParams p;
  p.field_speed = V;
  p.accel_distance = fa * L;
  p.hold_distance = fh * L;
  p.decel_distance = fd * L;
  p.start_time = t0;
  return SpeedProfile(p);
}

SpeedProfile::Phase SpeedProfile::phase(double t) const {
  if (p_.field_speed == 0 || t < p_.start_time) return t < p_.start_time ? Phase::Before : Phase::Stopped;
  if (t < t1_) return Phase::Accelerate;
  if (t < t2_) return Phase::Hold;
  if (t < t3_) return Phase::Decelerate;
  return Phase::Stopped;
}

double SpeedProfile::position(double t) const {
  const double V = p_.field_speed;
  switch (phase(t)) {
    case Phase::Before: return 0;
    case Phase::Accelerate: { const double s = t - p_.start_time; return 0.5 * a_ * s * s; }
    case Phase::Hold: return p_.accel_distance + V * (t - t1_);
    case Phase::Decelerate: {
      const double s = t - t2_;
      return p_.accel_distance + p_.hold_distance + V * s - 0.5 * d_ * s * s;
    }
    case Phase::Stopped: return travel();
  }
  return 0;
}

double SpeedProfile::velocity(double t) const {
  switch (phase(t)) {
    case Phase::Before: return 0;
    case Phase::Accelerate: return a_ * (t - p_.start_time);
    case Phase::Hold: return p_.field_speed;
    case Phase::Decelerate: return p_.field_speed - d_ * (t - t2_);
    case Phase::Stopped: return 0;
  }
  return 0;
}

double SpeedProfile::acceleration(double t) const {
  switch (phase(t)) {
    case Phase::Accelerate: return a_;
    case Phase::Decelerate: return -d_;
    default: return 0;
  }
}

}  // namespace coupling
