#pragma once
// Synthetic recordings (issue #7, `trench-simulation synthesize`): a trench run converted into a
// diagnosis::Recording (diagnosis/recording.hpp) and measurement noise added to it, with random
// numbers that are the same on every platform.
#include <cstdint>
#include <random>
#include <string>

#include "coupling/trench_run.hpp"
#include "dem/hash.hpp"
#include "diagnosis/recording.hpp"

namespace diagnosis {

// Standard normal deviates by the Box-Muller transform (Box & Muller 1958, Ann. Math. Statist.
// 29, 610-611) on 53-bit uniforms of std::mt19937_64: u1 = 1 - (bits >> 11) 2^-53 in (0, 1],
// u2 = (bits >> 11) 2^-53 in [0, 1), z0 = sqrt(-2 ln u1) cos(2 pi u2), z1 = sqrt(-2 ln u1)
// sin(2 pi u2), returned in that order. (std::normal_distribution's algorithm differs between
// standard libraries, so its numbers are not reproducible across them.)
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : rng_(seed) {}
  double next();

 private:
  std::mt19937_64 rng_;
  bool have_ = false;
  double spare_ = 0;
};

// Adds Gaussian measurement noise in this order from one NormalSource(seed): for every force row
// i, fx_i then fz_i (sd force_sd, N); then for every station in order and every point in order,
// z (sd profile_sd, m). The deviates are drawn whatever the sds (an sd of 0 adds nothing), so the
// profile noise of a seed does not depend on the force noise. Sets conditions.noise_force /
// noise_profile to the sds that are > 0.
void add_measurement_noise(Recording& rec, double force_sd, double profile_sd, std::uint64_t seed);

// A finished trench run as a recording (before noise):
//   conditions: depth = the tool depth, nominal_speed as given (the case's, not an effect's),
//     bin_length, data zone [zone_x0, zone_x1] of the run, stations = the run's station x
//   force.csv: one row per force sample of the trace: x = the tip position, as its running
//     maximum (the joint's sub-micrometre recoil at the stop would make it decrease), t = sample
//     time since the start of the tool's travel, fx = the load cell's x (draft), fz = m g -
//     sensor z (the soil's vertical force on the tool, up; coupling/trench_run.hpp), speed_mps =
//     the tractor's speed at the sample time (as a radar speed sensor would record it)
//   profiles.csv: each station's surface after the run, the bins that hold particles.
// Throws RecordingError when a station has fewer than 2 points.
Recording recording_from_trench(const coupling::TrenchRun& run, const coupling::TrenchResults& res, double nominal_speed,
                                const std::string& name, const std::string& source);

// FNV-1a 64-bit hash of the text as 16 hex digits (names that reveal nothing of the text).
using dem::fnv1a_hex;

}  // namespace diagnosis
