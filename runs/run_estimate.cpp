#include "runs/run_estimate.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dem/simulation.hpp"

namespace trench {

namespace {
// Peak RSS of two real `trench-simulation run --no-pictures` runs, cases/trench_default.toml
// with coarse_grain_diameter 0.035 and 0.025 m (bin build and trench run, no checkpoint, 2
// threads): 3218 particles 49,928 KiB, 8915 particles 58,980 KiB: 1627 B per particle over a
// base of 46 MB. A checkpoint (write or resume) holds the state a second and third time (the
// captured copy and the file's buffer, about 3 x the 400 B per particle of the state file):
// 1200 B per particle more, by that count, not measured. Bonds: x 1.5 on the measured part, a
// guess (not measured).
constexpr double kBytesPerParticle = 1650;
constexpr double kCheckpointBytesPerParticle = 1200;
constexpr double kBaseBytes = 46e6;
constexpr double kBondFactor = 1.5;
// one thread; from the default case's 54 s (README, idle, 2 threads): about 9,000 particles over
// about 60,000 steps (bin build and run) is 1e-7 s per particle-step at 2 threads. Rough.
constexpr double kSecondsPerParticleStep = 2.0e-7;
constexpr double kBuildSeconds = 0.3;                // simulated s per layer for the bin's build
constexpr double kSolidFraction = 0.6;

std::string human_bytes(double b) {
  char s[64];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(s, sizeof s, "%.1f GiB", b / (1024.0 * 1024 * 1024));
  else std::snprintf(s, sizeof s, "%.0f MiB", b / (1024.0 * 1024));
  return s;
}
std::string human_time(double t) {
  char s[64];
  if (t < 120) std::snprintf(s, sizeof s, "%.0f s", t);
  else if (t < 7200) std::snprintf(s, sizeof s, "%.0f min", t / 60);
  else if (t < 2 * 86400) std::snprintf(s, sizeof s, "%.1f h", t / 3600);
  else std::snprintf(s, sizeof s, "%.1f days", t / 86400);
  return s;
}
}  // namespace

double available_memory_bytes() {
  if (const char* e = std::getenv("TRENCH_MEM_AVAILABLE")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && v > 0) return v;
  }
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0;
}

std::string RunEstimate::text() const {
  std::ostringstream os;
  char n[64];
  std::snprintf(n, sizeof n, "%.3g", particles);
  os << "about " << n << " particles, " << human_bytes(bytes) << " of memory";
  if (available_bytes > 0) os << " (" << human_bytes(available_bytes) << " available)";
  if (seconds > 0) {
    char st[64];
    std::snprintf(st, sizeof st, "%.3g", steps);
    os << ", roughly " << human_time(seconds) << " of wall time (" << st << " steps";
    if (dt > 0) {
      char d[32];
      std::snprintf(d, sizeof d, "%.3g", dt);
      os << " of " << d << " s";
    }
    os << ")";
  }
  return os.str();
}

RunEstimate estimate_soil_bin_run(const dem::SoilBinSpec& spec, double simulated_seconds) {
  RunEstimate e;
  const double mu = spec.mean_diameter(), sd = spec.std_diameter();
  const double overfill = spec.overfill_height > 0 ? spec.overfill_height : std::max(0.1 * spec.depth, 3 * mu);
  const double volume = spec.length * spec.width * (spec.depth + overfill);
  const double vp = M_PI / 6 * (mu * mu * mu + 3 * mu * sd * sd);
  e.particles = vp > 0 ? volume * kSolidFraction / vp : 0;
  e.bytes = kBaseBytes + e.particles * (kBytesPerParticle * (spec.form_bonds ? kBondFactor : 1.0) + kCheckpointBytesPerParticle);
  e.available_bytes = available_memory_bytes();
  // the resolved time step from the materials alone (no particle is made)
  try {
    dem::Simulation scratch;
    const dem::SoilBinSetup su = dem::setup_soil_bin(spec, scratch);
    e.dt = scratch.params.dt;
    (void)su;
  } catch (const std::exception&) {
    e.dt = 0;
  }
  if (e.dt > 0) {
    const double sim_s = simulated_seconds + kBuildSeconds * static_cast<double>(std::max<std::size_t>(1, spec.layers.size()));
    e.steps = sim_s / e.dt;
    e.seconds = e.steps * e.particles * kSecondsPerParticleStep / std::max(1, spec.threads);
  }
  return e;
}

RunEstimate check_soil_bin_fits(const dem::SoilBinSpec& spec, double simulated_seconds, bool allow_large,
                                const std::string& who, const std::string& override_flag) {
  const RunEstimate e = estimate_soil_bin_run(spec, simulated_seconds);
  std::fprintf(stderr, "%s: estimate: %s\n", who.c_str(), e.text().c_str());
  if (e.available_bytes > 0 && e.bytes > e.available_bytes) {
    if (!allow_large) {
      char b[96];
      std::snprintf(b, sizeof b, "%g x %g x %g m of %.3g mm particles", spec.length, spec.width, spec.depth,
                    1e3 * spec.mean_diameter());
      throw std::runtime_error(std::string("the soil bin (") + b + ") would need " + e.text() +
                               ": more memory than this machine has available. Use a smaller bin or coarser particles "
                               "([soil_bin] coarse_grain_diameter), or pass " + override_flag + " to try anyway");
    }
    std::fprintf(stderr, "%s: warning: the estimate exceeds the available memory; going on (%s)\n", who.c_str(),
                 override_flag.c_str());
  }
  return e;
}

}  // namespace trench
