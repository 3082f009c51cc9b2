#include "apps/cmd_soil_bin.hpp"

#include <functional>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/cmd_scene.hpp"   // exit_code()
#include "runs/progress.hpp"
#include "runs/run_estimate.hpp"
#include "runs/run_output.hpp"
#include "case_io/soil_bin_case.hpp"
#include "apps/soil_bin_pictures.hpp"
#include "runs/summary.hpp"
#include "dem/soil_bin.hpp"

#include "dem/bonds.hpp"

namespace trench::apps {

int run_soil_bin(const std::string& case_path, const std::string& out_dir, int threads_override, bool pictures,
                 bool allow_large) {
  cases::SoilBinCase sc;
  cases::load_soil_bin_case(case_path, sc);
  std::string source;
  {
    std::ifstream f(case_path);
    std::stringstream ss;
    ss << f.rdbuf();
    source = ss.str();
  }
  dem::SoilBinSpec& spec = sc.spec;
  if (threads_override > 0) spec.threads = threads_override;
  dem::Simulation sim;
  dem::BondModel* bonds = nullptr;
  std::unique_ptr<dem::BondModel> bond_model;
  if (spec.form_bonds) {
    bond_model = std::make_unique<dem::BondModel>(sim, spec.seed);
    bonds = bond_model.get();
  }
  std::fprintf(stderr, "soil-bin: %g x %g x %g m, %zu layers, diameter %.3g mm%s, seed %llu, %d thread(s)\n", spec.length,
               spec.width, spec.depth, spec.layers.size(), 1e3 * spec.mean_diameter(),
               spec.coarse_grain_diameter > 0 ? " (coarse grained)" : "", static_cast<unsigned long long>(spec.seed),
               spec.threads);
  // the size before anything is allocated (refused beyond the memory available), and the output
  // folder checked for writing before the build, not after it
  check_soil_bin_fits(spec, 0.0, allow_large, "soil-bin");
  RunOutput out(out_dir);
  SoilBinProgressLines lines("soil-bin ", "", sim.params.dt);
  const dem::SoilBinReport rep = dem::build_soil_bin(spec, sim, bonds, std::ref(lines));
  lines.finish(rep.stages.empty() ? 0.0 : rep.stages.back().steps * sim.params.dt,
               rep.stages.empty() ? 0 : rep.stages.back().steps);
  dem::save_soil_bin(out.file("soil_bin.bin").string(), sim, bonds, spec);
  nlohmann::json j;
  j["case"] = sc.path;
  j["soil_bin"] = cases::soil_bin_report_json(spec, rep);
  j["simulation"] = simulation_summary(sim);
  j["state_file"] = "soil_bin.bin";
  SoilBinPictures pics;
  if (pictures) pics = draw_soil_bin_pictures(out.file(""), spec, sim, rep);
  else pics.skipped = "--no-pictures";
  j["pictures"] = pics.files;
  if (!pics.skipped.empty()) j["pictures_skipped"] = pics.skipped;
  write_file_atomic(out.file("summary.json"), j.dump(2) + "\n");
  write_file_atomic(out.file("case.toml"), source);
  out.commit();
  std::fprintf(stderr,
               "soil-bin: %zu particles (%zu generated, %zu trimmed), %lld steps = %.3g s simulated in %.1f s; "
               "dt = %.3g s = %.3f x Rayleigh; coordination %.2f; bonds %zu formed, %zu active (%.2f per particle)\n",
               rep.particles, rep.generated, rep.trimmed, rep.settle_steps, rep.settle_time, rep.wall_seconds, rep.dt,
               rep.rayleigh > 0 ? rep.dt / rep.rayleigh : 0.0, rep.mean_coordination, rep.bonds_formed, rep.bonds_active,
               rep.bonds_per_particle);
  for (const auto& L : rep.layers)
    std::fprintf(stderr,
                 "soil-bin:   %-8s %6zu particles, bulk density %.0f kg/m^3, solid fraction %.3f (interior %.3f; %.3f "
                 "before cohesion), coordination %.2f\n",
                 L.name.c_str(), L.particles, L.bulk_density, L.solid_fraction, L.solid_fraction_interior,
                 L.solid_fraction_settled, L.mean_coordination);
  if (!pics.skipped.empty() && pictures) std::fprintf(stderr, "soil-bin: PNGs skipped: %s\n", pics.skipped.c_str());
  for (const auto& f : pics.files) std::fprintf(stderr, "soil-bin: picture %s\n", f.c_str());
  std::fprintf(stderr, "soil-bin: wrote %s\n", out.final_dir().c_str());
  return 0;
}

void register_soil_bin(CLI::App& app) {
  auto* sub = app.add_subcommand("soil-bin", "Build a settled, levelled, bonded stratified soil bin and save its state");
  auto* case_path = new std::string;
  auto* out = new std::string("out/soil_bin");
  auto* threads = new int(0);
  sub->add_option("--case", *case_path, "soil-bin case file (TOML, a [soil_bin] table)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", *out, "output folder (written atomically): soil_bin.bin, summary.json, case.toml, cross_section.png, side.png");
  sub->add_option("--threads", *threads, "override soil_bin.threads")->check(CLI::Range(1, 256));
  auto* pictures = new bool(true);
  auto* allow_large = new bool(false);
  sub->add_flag("--allow-large", *allow_large,
                "build the bin even when its estimated memory exceeds the memory available (see the estimate printed)");
  sub->add_flag("--no-pictures{false}", *pictures,
                "skip cross_section.png and side.png (without an X display the command re-runs itself under "
                "xvfb-run -a when installed)");
  sub->callback([=] {
    if (*pictures) soil_bin_reexec_under_xvfb_if_needed();
    exit_code() = run_soil_bin(*case_path, *out, *threads, *pictures, *allow_large);
  });
}

}  // namespace trench::apps
