#pragma once
// The peer benchmark workloads W1 and W2 of ../shared/bench/peers/README.md, set up as LIGGGHTS
// and LAMMPS run them there (`trench-simulation bench`, bench/run_bench.sh), so that
// particle-timesteps per second and peak memory can be compared in one command.
//
//   W1: Hertz-Mindlin, e = 0.5 (the EDEM/LIGGGHTS damping rule), mu = 0.5, constant-torque
//       rolling friction 0.1, a 0.1 m box of plane walls with the same law, 2.5 mm spheres
//   W2: W1 plus JKR V2, gamma = 0.25 J/m^2 (the pull-off force of LAMMPS' jkr 0.5), walls
//       non-cohesive; it starts from a settled W1 bed
#include <string>
#include <utility>
#include <vector>

#include "dem/simulation.hpp"

namespace trench::bench {

struct BenchOptions {
  std::string workload = "W1";
  long long particles = 100000;
  long long steps = 5000;        // timed steps
  long long settle_steps = 15000;
  int threads = 1;
  std::string settled;   // state file: loaded if present, else written after settling
  std::string data;      // LAMMPS data file (gen_data.py) instead of the built-in lattice
  bool settle_only = false;
  std::string csv;       // append a row in ../shared/bench/peers results.csv format
  int rep = 1;
};

struct BenchResult {
  bool settled_only = false;     // settle_only: the bed was written, nothing timed
  double particles = 0, loop_seconds = 0, ptps = 0;
  long peak_rss_kb = 0;
  double contacts_per_particle = 0;
  long long neighbour_builds = 0;
  double dt_over_rayleigh = 0, kinetic_energy = 0;
  std::vector<std::pair<std::string, double>> stages;   // seconds per step stage (dem::Stage)
};

// The materials, walls and step of a workload (std::invalid_argument for another name).
void setup_workload(dem::Simulation& sim, const std::string& workload);
// The initial lattice of gen_data.py: 36 x 36 per layer, spacing L/36, jitter +-0.12 mm,
// velocities uniform in +-0.25 m/s.
void fill_lattice(dem::Simulation& sim, long long n, unsigned seed);
// A LAMMPS data file (atom style sphere: Atoms rows `id type diameter density x y z`, optional
// Velocities rows `id vx vy vz`). std::runtime_error naming the file and line for a row that does
// not parse, a non-positive diameter or density, or no Atoms section.
void read_lammps_data(dem::Simulation& sim, const std::string& path);
// Settles (or loads the settled bed), then times `steps` steps; the settling and the bed go to
// stderr and `settled`, the result row to `csv` when given.
BenchResult run_workload(const BenchOptions& o);

}  // namespace trench::bench
