#pragma once
// Size of a run before it starts (issue #23, "runs that cannot finish"): the particle count a
// soil-bin spec asks for, the memory it will take and a rough time, printed before the bin is
// built and refused (without allocating anything) when the memory would exceed what the machine
// has available, unless the caller overrides.
//
// MODEL. particles = bin volume (length x width x (depth + overfill)) x solid fraction / mean
// particle volume, with the settled solid fraction 0.6 (the upper end of the settling laws'
// 0.48-0.63, dem/soil_bin.hpp, so the count errs high) and the mean volume pi/6 (mu^3 + 3 mu
// sigma^2) of the resolved diameter distribution. memory = base + particles x (bytes per particle,
// x 1.5 with bonds, + a checkpoint's copies): the base and bytes per particle measured on two real
// runs (peak RSS against particle count), the rest counted (run_estimate.cpp). time = particle-steps x seconds per particle-step (from the default case's
// wall time) / threads, for the simulated seconds given: an order of
// magnitude, not a promise.
#include <cstdint>
#include <string>

#include "dem/soil_bin.hpp"

namespace trench {

struct RunEstimate {
  double particles = 0;
  double bytes = 0;            // peak resident memory, estimated
  double dt = 0;               // s, the resolved time step (0: unknown)
  double steps = 0;            // for `simulated_seconds`
  double seconds = 0;          // wall time, rough
  double available_bytes = 0;  // MemAvailable of /proc/meminfo (0: unknown)
  std::string text() const;    // one line: "about N particles, M GiB of memory (A GiB available), ~T of wall time"
};

// `simulated_seconds`: the simulated time the caller will run after the bin is built (0: none);
// the bin's own build is counted as kBuildSeconds of simulated time per layer.
RunEstimate estimate_soil_bin_run(const dem::SoilBinSpec& spec, double simulated_seconds);

// Prints the estimate on stderr under `who` and throws std::runtime_error with it when the
// memory would exceed what is available and `allow_large` is false. Allocates no particle.
RunEstimate check_soil_bin_fits(const dem::SoilBinSpec& spec, double simulated_seconds, bool allow_large,
                                const std::string& who, const std::string& override_flag = "--allow-large");

// MemAvailable of /proc/meminfo in bytes, or 0 when it cannot be read. The environment variable
// TRENCH_MEM_AVAILABLE (bytes) overrides it (tests).
double available_memory_bytes();

}  // namespace trench
