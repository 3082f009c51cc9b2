#include "apps/cmd_scene.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runs/progress.hpp"
#include "runs/run_output.hpp"
#include "case_io/scene_case.hpp"
#include "runs/summary.hpp"
#include "dem/bonds.hpp"
#include "trench_embedded_cases.hpp"

namespace fs = std::filesystem;

namespace trench::apps {

namespace {
void write_rows(std::ostream& os, const dem::Simulation& s) {
  const auto& p = s.particles;
  // rows by particle id so output does not depend on the internal (re-sorted) order
  std::vector<std::size_t> order(p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  char buf[512];
  for (std::size_t i : order) {
    const auto &x = p.x[i], &v = p.v[i], &w = p.w[i], &f = p.f[i], &t = p.t[i];
    std::snprintf(buf, sizeof buf,
                  "%.9g,%lld,%.12g,%.12g,%.12g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.time,
                  static_cast<long long>(p.id[i]), x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z(),
                  f.x(), f.y(), f.z(), t.x(), t.y(), t.z());
    os << buf;
  }
}
}  // namespace

int run_scene(const std::string& case_path, const std::string& case_text, const std::string& out_dir,
              int threads_override) {
  cases::SceneCase sc;
  std::string source = case_text;
  if (!case_path.empty()) {
    std::ifstream f(case_path);
    if (!f) throw cases::CaseError(case_path + ": cannot open case file");
    std::stringstream ss;
    ss << f.rdbuf();
    source = ss.str();
    cases::load_scene(case_path, sc);
  } else {
    fs::path tmp = fs::temp_directory_path() / ("trench_demo_" + std::to_string(::getpid()) + ".toml");
    { std::ofstream(tmp) << case_text; }
    try {
      cases::load_scene(tmp.string(), sc);
    } catch (...) {
      fs::remove(tmp);
      throw;
    }
    fs::remove(tmp);
    sc.path = "(embedded default demo case cases/demo_cohesive_bed.toml)";
  }
  if (threads_override > 0) sc.sim.params.threads = threads_override;
  dem::Simulation& sim = sc.sim;
  if (sim.particles.size() == 0) throw cases::CaseError(sc.path + ": the scene has no particles");
  // Bonding V2: formed at bond_formation_time (default 0 when some interaction has bond parameters)
  std::unique_ptr<dem::BondModel> bonds;
  {
    const double tb = sc.run.bond_formation_time;
    const bool any = sim.materials.any_bond();
    if (!std::isnan(tb) && tb >= 0 && !any)
      throw cases::CaseError(sc.path + ": simulation.bond_formation_time is set but no [[interactions]] entry has bond parameters");
    const double t_form = std::isnan(tb) ? (any ? 0.0 : -1.0) : tb;
    if (t_form >= 0) {
      bonds = std::make_unique<dem::BondModel>(sim, sc.run.seed);
      bonds->set_formation_time(t_form);
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  sim.initialize();
  const auto& ts = sim.time_step_report();
  std::fprintf(stderr, "scene: %zu particles, %zu walls, dt = %.3g s = %.3f x stable step %.3g s (%s), %.3f x Rayleigh %.3g s\n",
               sim.particles.size(), sim.walls.size(), ts.dt, ts.ratio_to_stable(), ts.stable, ts.limiting.c_str(),
               ts.ratio_to_rayleigh(), ts.rayleigh);
  RunOutput out(out_dir);
  std::ofstream csv(out.file("particles.csv"));
  csv << "t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz\n";
  const long long nsteps = static_cast<long long>(std::llround(sc.run.duration / sim.params.dt));
  const long long every =
      sc.run.output_interval > 0 ? std::max(1LL, static_cast<long long>(std::llround(sc.run.output_interval / sim.params.dt))) : 0;
  write_rows(csv, sim);
  Progress prog("scene", sc.run.duration);
  // bonds.csv: formed, active and broken bonds over time, broken ones also per soil layer (the
  // lower layer index of the pair, dem/bonds.hpp)
  std::ofstream bcsv;
  int nlayers = 0;
  if (bonds) {
    for (int l : sim.particles.layer) nlayers = std::max(nlayers, l + 1);
    bcsv.open(out.file("bonds.csv"));
    bcsv << "t,formed,active,broken";
    for (int l = 0; l < nlayers; ++l) bcsv << ",broken_layer_" << l;
    bcsv << "\n";
  }
  auto write_bonds = [&] {
    if (!bonds) return;
    bcsv << sim.time << "," << bonds->formed() << "," << bonds->active() << "," << bonds->broken();
    const auto& by = bonds->broken_by_layer();
    for (int l = 0; l < nlayers; ++l) bcsv << "," << (static_cast<std::size_t>(l) < by.size() ? by[l] : 0);
    bcsv << "\n";
  };
  for (long long s = 1; s <= nsteps; ++s) {
    sim.step();
    if ((every > 0 && s % every == 0) || s == nsteps) {
      write_rows(csv, sim);
      write_bonds();
    }
    prog.update(sim.time, sim.step_count);
  }
  prog.finish(sim.time, sim.step_count);
  csv.close();
  if (!csv) throw std::runtime_error("writing particles.csv failed");
  if (bonds) {
    bcsv.close();
    if (!bcsv) throw std::runtime_error("writing bonds.csv failed");
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j = simulation_summary(sim);
  j["case"] = sc.path;
  j["steps"] = sim.step_count;
  j["wall_seconds"] = wall_s;
  j["duration_s"] = sc.run.duration;
  j["bonds_formed"] = bonds ? bonds->formed() : 0;
  j["bonds_broken"] = bonds ? bonds->broken() : 0;
  j["bonds_broken_by_separation"] = bonds ? bonds->broken_by_separation() : 0;
  j["bonds_active"] = bonds ? bonds->active() : 0;
  write_file_atomic(out.file("summary.json"), j.dump(2) + "\n");
  write_file_atomic(out.file("case.toml"), source);
  out.commit();
  std::fprintf(stderr, "scene: wrote %s (%lld steps in %.1f s)\n", out.final_dir().c_str(), sim.step_count, wall_s);
  return 0;
}

void register_scene(CLI::App& app) {
  auto* sub = app.add_subcommand("scene", "Run an explicit scene: particles and walls listed in a TOML case");
  auto* case_path = new std::string;
  auto* out = new std::string("out/scene");
  auto* threads = new int(0);
  sub->add_option("--case", *case_path, "scene case file (TOML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", *out, "output folder (written atomically)");
  sub->add_option("--threads", *threads, "override [simulation] threads");
  sub->callback([=] { exit_code() = run_scene(*case_path, "", *out, *threads); });
}

}  // namespace trench::apps
