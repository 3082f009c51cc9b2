#pragma once
// Prescribed tractor motion along +x: still until start_time, then constant acceleration to the
// field speed over accel_distance, hold it over hold_distance, constant deceleration to rest over
// decel_distance, then still. Position and velocity are analytic and continuous (the
// acceleration steps between the zones). Distances in metres; scaled_to_bin() sets them as
// fractions of a soil bin's length.
namespace coupling {

struct SpeedProfileParams {
  double field_speed = 0;      ///< m/s (0: the tractor stays at rest)
  double accel_distance = 0;   ///< m, > 0 when field_speed > 0
  double hold_distance = 0;    ///< m, >= 0
  double decel_distance = 0;   ///< m, > 0 when field_speed > 0
  double start_time = 0;       ///< s, the tractor is still before
};

class SpeedProfile {
 public:
  enum class Phase { Before, Accelerate, Hold, Decelerate, Stopped };

  SpeedProfile() = default;   // at rest forever
  explicit SpeedProfile(const SpeedProfileParams& p);   // throws std::invalid_argument
  /// Zones as fractions of the bin length (accel + hold + decel <= 1 is not required).
  static SpeedProfile scaled_to_bin(double bin_length, double field_speed, double accel_fraction,
                                    double hold_fraction, double decel_fraction, double start_time = 0);

  const SpeedProfileParams& params() const { return p_; }
  double position(double t) const;       ///< m travelled since start_time
  double velocity(double t) const;       ///< m/s
  double acceleration(double t) const;   ///< m/s^2 (right-continuous at zone ends)
  Phase phase(double t) const;
  double accel_end() const { return t1_; }   ///< s, field speed reached
  double hold_end() const { return t2_; }    ///< s, deceleration starts
  double end_time() const { return t3_; }    ///< s, at rest again
  double acceleration_magnitude() const { return a_; }
  double deceleration_magnitude() const { return d_; }
  double travel() const { return p_.accel_distance + p_.hold_distance + p_.decel_distance; }

 private:
  SpeedProfileParams p_;
  double a_ = 0, d_ = 0, t1_ = 0, t2_ = 0, t3_ = 0;
};

}  // namespace coupling
