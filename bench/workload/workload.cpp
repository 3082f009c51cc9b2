// The peer workloads W1 and W2 (bench/workload/workload.hpp).
#include "bench/workload/workload.hpp"

#include <sys/resource.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "dem/checkpoint.hpp"

namespace trench::bench {

// W1: Hertz–Mindlin, e = 0.5 (EDEM/LIGGGHTS damping rule), mu = 0.5, constant-torque rolling
// friction 0.1, walls with the same law. W2: W1 plus JKR V2, gamma = 0.25 J/m^2 (same pull-off
// force as LAMMPS' jkr 0.5), walls non-cohesive.
void setup_workload(dem::Simulation& sim, const std::string& w) {
  if (w != "W1" && w != "W2") throw std::invalid_argument("bench: workload must be W1 or W2, not '" + w + "'");
  dem::Material soil{"particle", 1810.0, 2.6e6, 0.0, 0.3};
  dem::Material wall{"wall", 7850.0, 2.6e6, 0.0, 0.3};
  const int a = sim.materials.add_material(soil);
  const int b = sim.materials.add_material(wall);
  dem::InteractionParams p;
  p.restitution = 0.5;
  p.damping_rule = dem::DampingRule::Edem;
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = dem::RollingModel::ConstantTorque;
  sim.materials.set_interaction(a, b, p);
  if (w == "W2") p.surface_energy = 0.25;
  sim.materials.set_interaction(a, a, p);
  const double L = 0.1;
  for (auto [pt, n] : {std::pair{dem::Vec3(0, 0, 0), dem::Vec3(1, 0, 0)}, {dem::Vec3(L, 0, 0), dem::Vec3(-1, 0, 0)},
                       {dem::Vec3(0, 0, 0), dem::Vec3(0, 1, 0)}, {dem::Vec3(0, L, 0), dem::Vec3(0, -1, 0)},
                       {dem::Vec3(0, 0, 0), dem::Vec3(0, 0, 1)}}) {
    dem::Wall wl;
    wl.name = "wall";
    wl.type = dem::WallType::Plane;
    wl.point = pt;
    wl.normal = n;
    wl.material = b;
    sim.walls.push_back(wl);
  }
  sim.params.dt = 2e-5;
  sim.params.skin = 0.5e-3;
  sim.params.gravity = dem::Vec3(0, 0, -9.81);
}

// The initial lattice of gen_data.py (36 x 36 per layer, spacing L/36, jitter +-0.12 mm,
// velocities uniform in +-0.25 m/s); a data file written by gen_data.py may be read instead.
void fill_lattice(dem::Simulation& sim, long long n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jit(-0.12e-3, 0.12e-3), vel(-0.25, 0.25);
  const double S = 0.1 / 36;
  long long i = 0;
  for (int k = 0; i < n; ++k)
    for (int jy = 0; jy < 36 && i < n; ++jy)
      for (int jx = 0; jx < 36 && i < n; ++jx) {
        dem::Vec3 x((jx + 0.5) * S + jit(rng), (jy + 0.5) * S + jit(rng), (k + 0.5) * S + jit(rng));
        dem::Vec3 v(vel(rng), vel(rng), vel(rng));
        sim.particles.add(++i, 1.25e-3, 1810.0, 0, x, v);
      }
}

void read_lammps_data(dem::Simulation& sim, const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open data file");
  std::string line;
  enum { None, Atoms, Vel } sec = None;
  std::map<long long, dem::Vec3> vel;
  std::vector<std::tuple<long long, double, double, dem::Vec3>> atoms;
  int lineno = 0;
  auto bad = [&](const char* expected) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": '" + line.substr(0, 80) + "': expected " + expected);
  };
  while (std::getline(f, line)) {
    ++lineno;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (std::isalpha(static_cast<unsigned char>(line[first]))) {   // a section header
      sec = line.rfind("Atoms", first) == first ? Atoms : line.rfind("Velocities", first) == first ? Vel : None;
      continue;
    }
    std::istringstream is(line);
    if (sec == Atoms) {
      long long id; int type; double d, rho, x, y, z;
      if (!(is >> id >> type >> d >> rho >> x >> y >> z)) bad("an Atoms row 'id type diameter density x y z' (atom style sphere)");
      if (!(d > 0 && rho > 0 && std::isfinite(x) && std::isfinite(y) && std::isfinite(z)))
        bad("a diameter and density > 0 and finite coordinates");
      atoms.push_back({id, d, rho, dem::Vec3(x, y, z)});
    } else if (sec == Vel) {
      long long id; double vx, vy, vz;
      if (!(is >> id >> vx >> vy >> vz)) bad("a Velocities row 'id vx vy vz'");
      vel[id] = dem::Vec3(vx, vy, vz);
    }
  }
  if (atoms.empty()) throw std::runtime_error(path + ": no Atoms section (a LAMMPS data file of atom style sphere)");
  for (auto& [id, d, rho, x] : atoms) sim.particles.add(id, 0.5 * d, rho, 0, x, vel.count(id) ? vel[id] : dem::Vec3::Zero());
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}


BenchResult run_workload(const BenchOptions& o) {
  if (o.workload != "W1" && o.workload != "W2") throw std::invalid_argument("--workload must be W1 or W2");
  dem::Simulation sim;
  setup_workload(sim, o.workload);
  sim.params.threads = o.threads;
  const bool have_state = !o.settled.empty() && std::filesystem::exists(o.settled);
  if (have_state) {
    // the settled bed is always W1's; W2 has the same materials and switches cohesion on here
    dem::read_checkpoint(o.settled, "bench-settled", sim);
    std::fprintf(stderr, "bench: loaded settled bed %s (%zu particles)\n", o.settled.c_str(), sim.particles.size());
  } else {
    if (!o.data.empty()) read_lammps_data(sim, o.data);
    else fill_lattice(sim, o.particles, 12345);
    dem::Simulation& s = sim;
    if (o.workload == "W2") throw std::invalid_argument("W2 starts from a settled W1 bed: run W1 with --settled FILE first");
    s.initialize();
    std::fprintf(stderr, "bench: settling %zu particles for %lld steps\n", s.particles.size(), o.settle_steps);
    auto t0 = std::chrono::steady_clock::now();
    for (long long k = 0; k < o.settle_steps; ++k) {
      s.step();
      if ((k + 1) % 1000 == 0)
        std::fprintf(stderr, "  settle step %lld  KE %.3e J  contacts %zu  rebuilds %lld\n", k + 1, s.kinetic_energy(),
                     s.contact_count(), s.rebuilds);
    }
    double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "bench: settle loop %.2f s (%.3e PTPS)\n", el, s.particles.size() * o.settle_steps / el);
    if (!o.settled.empty()) dem::write_checkpoint(o.settled, "bench-settled", s);
    if (o.settle_only) {
      BenchResult r;
      r.settled_only = true;
      return r;
    }
  }
  const auto ts = sim.time_step_report();
  const long long rb0 = sim.rebuilds;
  auto t0 = std::chrono::steady_clock::now();
  for (long long k = 0; k < o.steps; ++k) sim.step();
  BenchResult r;
  r.loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.particles = static_cast<double>(sim.particles.size());
  r.ptps = r.particles * static_cast<double>(o.steps) / r.loop_seconds;
  r.peak_rss_kb = peak_rss_kb();
  r.contacts_per_particle = 2.0 * static_cast<double>(sim.contact_count()) / r.particles;
  r.neighbour_builds = sim.rebuilds - rb0;
  r.dt_over_rayleigh = ts.ratio_to_rayleigh();
  r.kinetic_energy = sim.kinetic_energy();
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    r.stages.emplace_back(dem::stage_name(static_cast<dem::Stage>(s)), sim.timers.seconds[s]);
  if (!o.csv.empty()) {
    std::ofstream f(o.csv, std::ios::app);
    f << "timed,trench," << o.workload << "," << o.threads << "," << o.rep << "," << o.steps << "," << static_cast<long long>(r.particles)
      << "," << r.loop_seconds << "," << static_cast<long long>(r.ptps) << "," << r.peak_rss_kb << "," << r.peak_rss_kb << ","
      << r.contacts_per_particle << "," << r.neighbour_builds << "\n";
    if (!f) throw std::runtime_error(o.csv + ": cannot append the result row");
  }
  return r;
}

}  // namespace trench::bench
