// `trench-simulation bench`: the peer workloads W1 and W2 of ../shared/bench/peers/README.md,
// set up as LIGGGHTS and LAMMPS run them there, so that particle-timesteps per second and peak
// memory can be compared in one command (bench/run_bench.sh).
#include "apps/cmd_bench.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "apps/cmd_scene.hpp"
#include "dem/checkpoint.hpp"
#include "dem/simulation.hpp"

namespace trench::apps {

namespace {

// W1: Hertz–Mindlin, e = 0.5 (EDEM/LIGGGHTS damping rule), mu = 0.5, constant-torque rolling
// friction 0.1, walls with the same law. W2: W1 plus JKR V2, gamma = 0.25 J/m^2 (same pull-off
// force as LAMMPS' jkr 0.5), walls non-cohesive.
void setup_workload(dem::Simulation& sim, const std::string& w) {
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
  while (std::getline(f, line)) {
    ++lineno;
    if (line.rfind("Atoms", 0) == 0) { sec = Atoms; continue; }
    if (line.rfind("Velocities", 0) == 0) { sec = Vel; continue; }
    std::istringstream is(line);
    if (sec == Atoms) {
      long long id; int type; double d, rho, x, y, z;
      if (is >> id >> type >> d >> rho >> x >> y >> z) atoms.push_back({id, d, rho, dem::Vec3(x, y, z)});
    } else if (sec == Vel) {
      long long id; double vx, vy, vz;
      if (is >> id >> vx >> vy >> vz) vel[id] = dem::Vec3(vx, vy, vz);
    }
  }
  if (atoms.empty()) throw std::runtime_error(path + ": no Atoms section");
  for (auto& [id, d, rho, x] : atoms) sim.particles.add(id, 0.5 * d, rho, 0, x, vel.count(id) ? vel[id] : dem::Vec3::Zero());
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

struct BenchOpts {
  std::string workload = "W1";
  long long particles = 100000;
  long long steps = 5000;
  long long settle_steps = 15000;
  int threads = 1;
  std::string settled;   // state file: loaded if present, else written after settling
  std::string data;      // LAMMPS data file (gen_data.py) instead of the built-in lattice
  bool settle_only = false;
  std::string csv;       // append a row in ../shared/bench/peers results.csv format
  int rep = 1;
};

int run_bench(const BenchOpts& o) {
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
    if (o.settle_only) return 0;
  }
  const auto ts = sim.time_step_report();
  const long long rb0 = sim.rebuilds;
  auto t0 = std::chrono::steady_clock::now();
  for (long long k = 0; k < o.steps; ++k) sim.step();
  const double loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(sim.particles.size());
  const double ptps = n * o.steps / loop;
  const long rss = peak_rss_kb();
  const double cpp = 2.0 * sim.contact_count() / n;
  std::printf("bench %s: particles %.0f  steps %lld  threads %d  loop %.2f s  PTPS %.3e  peak RSS %ld kB (%.0f B/particle)  "
              "contacts/particle %.2f  neighbour builds %lld  dt/Rayleigh %.3f  KE %.3e J\n",
              o.workload.c_str(), n, o.steps, o.threads, loop, ptps, rss, rss * 1024.0 / n, cpp, sim.rebuilds - rb0,
              ts.ratio_to_rayleigh(), sim.kinetic_energy());
  std::printf("stages:");
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    std::printf(" %s %.2f s", dem::stage_name(static_cast<dem::Stage>(s)), sim.timers.seconds[s]);
  std::printf("\n");
  if (!o.csv.empty()) {
    std::ofstream f(o.csv, std::ios::app);
    f << "timed,trench," << o.workload << "," << o.threads << "," << o.rep << "," << o.steps << "," << static_cast<long long>(n)
      << "," << loop << "," << static_cast<long long>(ptps) << "," << rss << "," << rss << "," << cpp << ","
      << (sim.rebuilds - rb0) << "\n";
  }
  return 0;
}

}  // namespace

void register_bench(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "Run the peer benchmark workloads W1/W2 (particle-timesteps per second, peak memory)");
  auto* o = new BenchOpts;
  sub->add_option("--workload", o->workload, "W1 (Hertz-Mindlin + CDT rolling) or W2 (W1 + JKR V2)")->check(CLI::IsMember({"W1", "W2"}));
  sub->add_option("--particles", o->particles, "particles (built-in lattice)");
  sub->add_option("--steps", o->steps, "timed steps");
  sub->add_option("--settle-steps", o->settle_steps, "settling steps before the timed phase (W1)");
  sub->add_option("--threads", o->threads, "OpenMP threads")->check(CLI::Range(1, 256));
  sub->add_option("--settled", o->settled, "state file of the settled bed: loaded if it exists, else written");
  sub->add_option("--data", o->data, "LAMMPS data file of the initial lattice (gen_data.py)");
  sub->add_flag("--settle-only", o->settle_only, "settle, write --settled and stop");
  sub->add_option("--csv", o->csv, "append a result row in the peers' results.csv format");
  sub->add_option("--rep", o->rep, "repetition index written to --csv");
  sub->callback([o] { exit_code() = run_bench(*o); });
}

}  // namespace trench::apps
