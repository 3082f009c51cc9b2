// `trench-simulation validate [--quick] [--plan F] --out DIR` (issue #6): runs the plan's DEM runs
// (three layers x angle of repose and direct shear, the field trench and its variants) as child
// processes, each cached under DIR/runs/<name>-<hash> so an interrupted validation resumes, then
// writes DIR/validation.json, DIR/REPORT.md and DIR/figures/ (validation/run_validation.hpp).
#include "apps/cmd_validate.hpp"

#include <cstdio>
#include <filesystem>

#include "runs/child_runs.hpp"
#include "validation/run_validation.hpp"

namespace trench::apps {

int& exit_code();

namespace {
namespace fs = std::filesystem;
}  // namespace

int run_validate(const std::string& plan_path, const std::string& out_dir, int workers, bool quick, int bins) {
  const nlohmann::ordered_json v = validation::run_validation(plan_path, out_dir, workers, quick, bins, runs::self_exe());
  for (const auto& q : v["field"])
    std::fprintf(stderr, "validate: %-13s field %8.2f %-2s  engine %s  (%s)\n", q["quantity"].get<std::string>().c_str(),
                 q["field"].get<double>(), q["unit"].get<std::string>().c_str(), q["engine"].dump().c_str(), q["error"].dump().c_str());
  const auto fails = validation::validation_failures(v);
  for (const auto& f : fails) std::fprintf(stderr, "validate: outside the bound: %s\n", f.c_str());
  std::fprintf(stderr, "validate: bar %s; wrote %s/REPORT.md and validation.json (%.0f s)\n", fails.empty() ? "met" : "missed",
               out_dir.c_str(), v["wall_seconds"].get<double>());
  return 0;
}

void register_validate(CLI::App& app) {
  auto* sub = app.add_subcommand("validate", "Validation against the field: lab verifications with the trench's parameters, the "
                                              "field trench and its convergence variants, the earthmoving equation, REPORT.md");
  auto* plan = new std::string;
  auto* out = new std::string("out/validation");
  auto* workers = new int(0);
  auto* quick = new bool(false);
  auto* bins = new int(0);
  sub->add_flag("--quick", *quick, "the reduced validation (cases/validation/quick.toml: coarser particles, smaller bin)");
  sub->add_option("--plan", *plan, "validation plan (default cases/validation/field.toml, or quick.toml with --quick)")
      ->check(CLI::ExistingFile);
  sub->add_option("--out", *out, "output folder (its runs/ is the cache)");
  sub->add_option("--workers", *workers, "DEM runs at once (overrides the plan)")->check(CLI::Range(1, 256));
  sub->add_option("--bins", *bins, "bins of the field trench (overrides the plan's trench_replicates; cached runs are reused)")
      ->check(CLI::Range(1, 64));
  sub->callback([=] {
    std::string p = *plan;
    if (p.empty()) {
      p = *quick ? "cases/validation/quick.toml" : "cases/validation/field.toml";
      if (!fs::exists(p))
        throw std::invalid_argument("validate: no --plan given and " + p + " does not exist here (run from the repository root or give --plan)");
    }
    exit_code() = run_validate(p, *out, *workers, *quick, *bins);
  });
}

}  // namespace trench::apps
