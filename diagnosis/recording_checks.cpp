// The checks of a recording's values (split from recording.cpp, issue #22), shared by
// load_recording (locations are file:line) and validate_recording (field names).
#include <cmath>
#include <string>
#include <vector>

#include "diagnosis/recording_detail.hpp"

namespace diagnosis::recording_detail {

void check_conditions(const Conditions& c, const KeyLoc& at) {
  if (c.name.empty()) fail(at("name") + ": expected a non-empty name");
  if (!std::isfinite(c.depth) || !(c.depth > 0 && c.depth <= limits::kMaxDepth))
    fail(at("depth_m") + ": expected a tool depth in (0, " + num(limits::kMaxDepth) +
         "] m (got " + num(c.depth) + "; a depth in mm?)");
  if (!std::isfinite(c.nominal_speed) ||
      !(c.nominal_speed > 0 && c.nominal_speed <= limits::kMaxSpeed))
    fail(at("nominal_speed_mps") + ": expected a speed in (0, " + num(limits::kMaxSpeed) +
         "] m/s (got " + num(c.nominal_speed) + "; km/h instead of m/s?)");
  if (!std::isfinite(c.bin_length) ||
      !(c.bin_length > 0 && c.bin_length <= limits::kMaxBinLength))
    fail(at("bin_length_m") + ": expected a length in (0, " + num(limits::kMaxBinLength) +
         "] m (got " + num(c.bin_length) + ")");
  if (!std::isfinite(c.zone_x0) || !std::isfinite(c.zone_x1) || !(c.zone_x0 >= 0) ||
      !(c.zone_x0 < c.zone_x1) || !(c.zone_x1 <= c.bin_length))
    fail(at("data_zone_m") + ": expected [x0, x1] with 0 <= x0 < x1 <= bin_length_m = " +
         num(c.bin_length) + " m (got [" + num(c.zone_x0) + ", " + num(c.zone_x1) + "])");
  if (c.stations.empty()) fail(at("stations_m") + ": expected at least one station");
  for (std::size_t i = 0; i < c.stations.size(); ++i) {
    const double s = c.stations[i];
    if (!std::isfinite(s) || s < 0 || s > c.bin_length)
      fail(at("stations_m") + ": station " + std::to_string(i + 1) + " = " + num(s) +
           " m lies outside the bin [0, " + num(c.bin_length) + "] m");
    if (i > 0 && !(s > c.stations[i - 1] + limits::kStationTolerance))
      fail(at("stations_m") + ": stations must be strictly increasing (station " +
           std::to_string(i + 1) + " = " + num(s) + " m after " + num(c.stations[i - 1]) + " m)");
  }
  if (c.noise_force && (!std::isfinite(*c.noise_force) || !(*c.noise_force > 0) ||
                        *c.noise_force > limits::kMaxForce))
    fail(at("force_N") + ": expected a noise sd in (0, " + num(limits::kMaxForce) + "] N (got " +
         num(*c.noise_force) + ")");
  if (c.noise_profile && (!std::isfinite(*c.noise_profile) || !(*c.noise_profile > 0) ||
                          *c.noise_profile > limits::kMaxAbsProfileZ))
    fail(at("profile_m") + ": expected a noise sd in (0, " + num(limits::kMaxAbsProfileZ) +
         "] m (got " + num(*c.noise_profile) + "; mm instead of m?)");
}

// Values already known to be finite (CSV conversion refuses the rest); in memory they are checked.
void check_force(const ForceSeries& f, const Conditions& c, const RowLoc& at,
                 const std::string& zone_ref, const std::string& file) {
  const std::size_t n = f.x.size();
  if (f.t.size() != n || f.fx.size() != n || f.fz.size() != n || (f.speed && f.speed->size() != n))
    fail(file + ": columns of different lengths");
  if (n == 0) fail(file + ": no force samples");
  const double lo = -limits::kTravelMargin * c.bin_length;
  const double hi = (1 + limits::kTravelMargin) * c.bin_length;
  std::size_t in_zone = 0;
  for (std::size_t i = 0; i < n; ++i) {
    auto finite = [&](double v, const char* col) {
      if (!std::isfinite(v)) fail(at(i, col) + ": '" + num(v) + "' is not a finite number");
    };
    finite(f.x[i], "x_m");
    finite(f.t[i], "t_s");
    finite(f.fx[i], "fx_N");
    finite(f.fz[i], "fz_N");
    if (f.x[i] < lo || f.x[i] > hi)
      fail(at(i, "x_m") + ": travel x = " + num(f.x[i]) + " m lies outside [" + num(lo) + ", " +
           num(hi) + "] m (bin length " + num(c.bin_length) + " m; x in mm?)");
    if (i > 0 && f.x[i] < f.x[i - 1])
      fail(at(i, "x_m") + ": travel x = " + num(f.x[i]) + " m is less than the previous row's " +
           num(f.x[i - 1]) + " m (travel must be non-decreasing)");
    if (i > 0 && !(f.t[i] > f.t[i - 1]))
      fail(at(i, "t_s") + ": time t = " + num(f.t[i]) + " s is not greater than the previous row's " +
           num(f.t[i - 1]) + " s (time must strictly increase)");
    if (std::abs(f.fx[i]) > limits::kMaxForce)
      fail(at(i, "fx_N") + ": |force| = " + num(std::abs(f.fx[i])) + " N exceeds " +
           num(limits::kMaxForce) + " N (force in mN?)");
    if (std::abs(f.fz[i]) > limits::kMaxForce)
      fail(at(i, "fz_N") + ": |force| = " + num(std::abs(f.fz[i])) + " N exceeds " +
           num(limits::kMaxForce) + " N (force in mN?)");
    if (f.speed) {
      const double v = (*f.speed)[i];
      finite(v, "speed_mps");
      if (v < 0 || v > limits::kMaxSpeed)
        fail(at(i, "speed_mps") + ": speed " + num(v) + " m/s outside [0, " +
             num(limits::kMaxSpeed) + "] m/s (km/h instead of m/s?)");
    }
    if (f.x[i] >= c.zone_x0 && f.x[i] <= c.zone_x1) ++in_zone;
  }
  if (in_zone < limits::kMinZoneSamples)
    fail(file + ": " + std::to_string(in_zone) + " force samples have x in the data zone [" +
         num(c.zone_x0) + ", " + num(c.zone_x1) + "] m (" + zone_ref + "); expected at least " +
         std::to_string(limits::kMinZoneSamples));
}

// One profile point: bounds on z and |y|.
void check_point(double y, double z, const RowLoc& at, std::size_t row) {
  if (!std::isfinite(y)) fail(at(row, "y_m") + ": '" + num(y) + "' is not a finite number");
  if (!std::isfinite(z)) fail(at(row, "z_m") + ": '" + num(z) + "' is not a finite number");
  if (std::abs(y) > limits::kMaxAbsProfileY)
    fail(at(row, "y_m") + ": |y| = " + num(std::abs(y)) + " m exceeds " +
         num(limits::kMaxAbsProfileY) + " m (y in mm?)");
  if (std::abs(z) > limits::kMaxAbsProfileZ)
    fail(at(row, "z_m") + ": z = " + num(z) + " m outside [-" + num(limits::kMaxAbsProfileZ) +
         ", " + num(limits::kMaxAbsProfileZ) + "] m (z in mm?)");
}

// A station's sorted points: count, strictly increasing y, span.
void check_station_points(const std::vector<double>& y, double station, const RowLoc& at,
                          const std::function<std::size_t(std::size_t)>& row_of,
                          const std::string& file) {
  if (y.size() < limits::kMinProfilePoints)
    fail(file + ": station x = " + num(station) + " m has " + std::to_string(y.size()) +
         " profile points; expected at least " + std::to_string(limits::kMinProfilePoints));
  for (std::size_t j = 1; j < y.size(); ++j)
    if (!(y[j] > y[j - 1]))
      fail(at(row_of(j), "y_m") + ": y = " + num(y[j]) + " m repeats (or precedes) another point of station x = " +
           num(station) + " m (y must be unique per station)");
  const double span = y.back() - y.front();
  if (span > limits::kMaxProfileYSpan)
    fail(at(row_of(y.size() - 1), "y_m") + ": the profile of station x = " + num(station) +
         " m spans " + num(span) + " m across the track; expected at most " +
         num(limits::kMaxProfileYSpan) + " m (y in mm?)");
}

void check_lab_row(const LabRow& r, const RowLoc& at, std::size_t row) {
  auto text_ok = [](const std::string& s) {
    return !s.empty() && s.find('\n') == std::string::npos && s.find('\r') == std::string::npos;
  };
  if (!text_ok(r.layer)) fail(at(row, "layer") + ": expected a non-empty one-line text");
  if (!text_ok(r.test)) fail(at(row, "test") + ": expected a non-empty one-line text");
  if (r.normal_stress && (!std::isfinite(*r.normal_stress) || *r.normal_stress < 0 ||
                          *r.normal_stress > limits::kMaxNormalStress))
    fail(at(row, "normal_stress_kPa") + ": normal stress " + num(*r.normal_stress) +
         " kPa outside [0, " + num(limits::kMaxNormalStress) + "] kPa (Pa instead of kPa?)");
  if (!std::isfinite(r.value)) fail(at(row, "value") + ": '" + num(r.value) + "' is not a finite number");
}

}  // namespace diagnosis::recording_detail
