// `trench-simulation bench`: the peer workloads W1 and W2 of ../shared/bench/peers/README.md,
// set up as LIGGGHTS and LAMMPS run them there, so that particle-timesteps per second and peak
// memory can be compared in one command (bench/run_bench.sh).
#include "apps/cmd_bench.hpp"

#include <cstdio>

#include "apps/cmd_scene.hpp"
#include "bench/workload/workload.hpp"

namespace trench::apps {

namespace {

int run_bench(const bench::BenchOptions& o) {
  const bench::BenchResult r = bench::run_workload(o);
  if (r.settled_only) return 0;
  std::printf("bench %s: particles %.0f  steps %lld  threads %d  loop %.2f s  PTPS %.3e  peak RSS %ld kB (%.0f B/particle)  "
              "contacts/particle %.2f  neighbour builds %lld  dt/Rayleigh %.3f  KE %.3e J\n",
              o.workload.c_str(), r.particles, o.steps, o.threads, r.loop_seconds, r.ptps, r.peak_rss_kb,
              static_cast<double>(r.peak_rss_kb) * 1024.0 / r.particles, r.contacts_per_particle, r.neighbour_builds,
              r.dt_over_rayleigh, r.kinetic_energy);
  std::printf("stages:");
  for (const auto& [name, s] : r.stages) std::printf(" %s %.2f s", name.c_str(), s);
  std::printf("\n");
  return 0;
}

}  // namespace

void register_bench(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "Run the peer benchmark workloads W1/W2 (particle-timesteps per second, peak memory)");
  auto* o = new bench::BenchOptions;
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
