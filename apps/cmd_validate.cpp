// `trench-simulation validate [--quick] [--plan F] --out DIR` (issue #6): runs the plan's DEM runs
// (three layers x angle of repose and direct shear, the field trench and its variants) as child
// processes, each cached under DIR/runs/<name>-<hash> so an interrupted validation resumes, then
// writes DIR/validation.json, DIR/REPORT.md and DIR/figures/ (apps/validate.hpp).
#include "apps/cmd_validate.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "apps/child_runs.hpp"
#include "apps/run_output.hpp"
#include "apps/validate.hpp"
#include "dem/hash.hpp"

namespace trench::apps {

int& exit_code();

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Run {
  std::string label, name, text;
  std::vector<std::string> args_head;   // {"lab", "aor"} or {"run"}
  bool pictures = false;
  double cost = 1;
  fs::path dir = {};
  json summary = {};
  bool may_fail = false;   // a lab replicate: if it does not finish it is left out of its mean and named
  std::string error = {};  // then: why (the error line of its log)
};

std::string slug(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
  return o;
}

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

// The cost of a trench run relative to a lab test: particles x steps ~ width length / d^4.
double trench_cost(const std::string& text) {
  const toml::table t = toml::parse(text);
  const double d = t.at_path("soil_bin.coarse_grain_diameter").value_or(t.at_path("soil_bin.particle_diameter_mean").value_or(2.5e-3));
  const double w = t.at_path("soil_bin.width").value_or(0.6), l = t.at_path("soil_bin.length").value_or(1.2);
  return 20 * (w / 0.5) * (l / 1.2) * std::pow(0.025 / d, 4);
}

}  // namespace

int run_validate(const std::string& plan_path, const std::string& out_dir, int workers, bool quick, int bins) {
  ValidationPlan plan = load_validation_plan(plan_path);
  if (bins > 0) {
    plan.trench_replicates = bins;
    plan.bins_from_command_line = true;
  }
  const int w = workers > 0 ? workers : plan.workers;
  const fs::path out(out_dir);
  fs::create_directories(out / "runs");

  std::vector<Run> runs;
  const int nbins = plan.trench_replicates;   // runs[0 .. nbins-1]: the field trench's bins, bin 1 (with pictures) first
  runs.push_back({"field trench" + std::string(nbins > 1 ? ", bin 1" : ""), "trench-field", trench_run_text(plan, nullptr), {"run"}, true});
  for (int b = 1; b < nbins; ++b)
    runs.push_back({"field trench, bin " + std::to_string(b + 1), "trench-field-bin" + std::to_string(b + 1), trench_run_text(plan, nullptr, b), {"run"}});
  for (const auto& v : plan.variants) runs.push_back({"trench: " + v.label, "trench-" + slug(v.label), trench_run_text(plan, &v), {"run"}});
  const std::string main_text = runs[0].text;
  const std::vector<LayerSlice> layers = trench_layers(main_text);
  // lab runs: aor_runs[L][r], verify_runs[L][r] (shear at the verification stress, the lab case's
  // own conditions) and shear_runs[L][r] (the Mohr-Coulomb stresses) index into runs
  std::vector<std::vector<std::size_t>> aor_runs(layers.size()), verify_runs(layers.size()), shear_runs(layers.size());
  auto tag = [](int n, int r, bool label) {
    if (n <= 1) return std::string();
    return label ? ", run " + std::to_string(r + 1) : "-r" + std::to_string(r + 1);
  };
  for (std::size_t L = 0; L < layers.size(); ++L) {
    const int nv = plan.verify_replicates, nm = plan.lab_replicates;
    for (int r = 0; r < nv; ++r) {
      aor_runs[L].push_back(runs.size());
      runs.push_back({"angle of repose, " + layers[L].name + tag(nv, r, true), "aor-" + slug(layers[L].name) + tag(nv, r, false),
                      lab_run_text(plan, "aor", main_text, L, r), {"lab", "aor"}});
      verify_runs[L].push_back(runs.size());
      runs.push_back({"shear verification, " + layers[L].name + tag(nv, r, true), "shear-verify-" + slug(layers[L].name) + tag(nv, r, false),
                      lab_run_text(plan, "shear", main_text, L, r, true), {"lab", "shear"}});
    }
    for (int r = 0; r < nm; ++r) {
      shear_runs[L].push_back(runs.size());
      runs.push_back({"direct shear, " + layers[L].name + tag(nm, r, true), "shear-" + slug(layers[L].name) + tag(nm, r, false),
                      lab_run_text(plan, "shear", main_text, L, r), {"lab", "shear"}, false,
                      static_cast<double>(plan.normal_stress_kPa.size())});
    }
  }
  for (auto& r : runs) {
    if (r.args_head[0] == "run") r.cost = trench_cost(r.text);
    else r.may_fail = true;
  }

  std::vector<ChildJob> jobs;
  std::vector<std::size_t> job_run;
  int cached = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Run& r = runs[i];
    const std::string key = r.text + (r.pictures ? "\npictures" : "") + "\n" TRENCH_VERSION;
    r.dir = out / "runs" / (r.name + "-" + dem::fnv1a_hex(key).substr(0, 12));
    if (const auto e = r.may_fail ? recorded_not_finished(r.dir) : std::nullopt) {   // did not finish before: not re-run
      r.error = *e;
      ++cached;
      std::fprintf(stderr, "validate: %s: did not finish before (%s), left out\n", r.label.c_str(), r.error.c_str());
      continue;
    }
    if (fs::exists(r.dir / "out" / "summary.json")) {
      r.summary = read_json(r.dir / "out" / "summary.json");
      ++cached;
      std::fprintf(stderr, "validate: %s: cached (%s)\n", r.label.c_str(), r.dir.c_str());
      continue;
    }
    fs::create_directories(r.dir);
    fs::remove_all(r.dir / "out");
    fs::remove_all(r.dir / "out.partial");
    write_file_atomic(r.dir / "case.toml", r.text);
    std::vector<std::string> args = r.args_head;
    for (const std::string& a : {std::string("--case"), (r.dir / "case.toml").string(), std::string("--out"), (r.dir / "out").string(),
                                 std::string("--threads"), std::string("1")})
      args.push_back(a);
    if (!r.pictures) args.push_back("--no-pictures");
    jobs.push_back({r.label, r.dir, args, r.cost});
    job_run.push_back(i);
  }
  std::fprintf(stderr, "validate: %s: %zu DEM runs (%d cached), %d at once, one thread each; cache %s\n", plan_path.c_str(),
               runs.size(), cached, w, (out / "runs").c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> failed;
  run_children(self_exe(), jobs, w, [&](std::size_t k, const ChildOutcome& o, const std::string& progress) {
    Run& r = runs[job_run[k]];
    if (!o.ok && r.may_fail) {
      r.error = record_not_finished(r.dir);
      std::fprintf(stderr, "validate: %s did not finish, left out of its mean: %s (%s) %s\n", r.label.c_str(), r.error.c_str(),
                   (r.dir / "log.txt").c_str(), progress.c_str());
      return;
    }
    if (!o.ok) {
      failed.push_back(r.label + " (see " + (r.dir / "log.txt").string() + ")");
      std::fprintf(stderr, "validate: %s FAILED (%s) %s\n", r.label.c_str(), (r.dir / "log.txt").c_str(), progress.c_str());
      return;
    }
    r.summary = read_json(r.dir / "out" / "summary.json");
    std::fprintf(stderr, "validate: %s done %s\n", r.label.c_str(), progress.c_str());
  });
  if (!failed.empty()) {
    std::string m = "validate: " + std::to_string(failed.size()) + " DEM run(s) failed:";
    for (const auto& f : failed) m += "\n  " + f;
    throw std::runtime_error(m + "\n(the runs that finished are cached: rerun the same command to go on)");
  }
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  ValidationInputs in;
  in.quick = quick;
  in.layers = layers;
  in.trench = runs[0].summary;
  for (int b = 0; b < nbins; ++b) in.trench_bins.push_back(runs[static_cast<std::size_t>(b)].summary);
  for (std::size_t k = 0; k < plan.variants.size(); ++k) in.variants.push_back(runs[static_cast<std::size_t>(nbins) + k].summary);
  for (std::size_t L = 0; L < layers.size(); ++L) {
    std::vector<json> a, b, c;
    auto gather = [&](const std::vector<std::size_t>& idx, std::vector<json>& dst, const std::string& what) {
      for (std::size_t i : idx) {
        if (!runs[i].error.empty()) {
          in.lab_not_finished.push_back({{"run", runs[i].label}, {"dir", fs::relative(runs[i].dir, out).string()}, {"error", runs[i].error}});
          continue;
        }
        dst.push_back(runs[i].summary);
      }
      if (dst.empty()) throw std::runtime_error("validate: no run of the " + what + " of layer " + layers[L].name + " finished");
    };
    gather(aor_runs[L], a, "angle of repose");
    gather(shear_runs[L], b, "Mohr-Coulomb shear tests");
    gather(verify_runs[L], c, "shear verification");
    in.aor.push_back(mean_lab_summary(a, "aor", plan.verify_stress_kPa));
    in.shear.push_back(mean_lab_summary(b, "shear", plan.verify_stress_kPa));
    in.shear_verify.push_back(mean_lab_summary(c, "shear", plan.verify_stress_kPa));
  }
  const json& tool = in.trench.at("params").at("tool");
  in.tool_depth_m = tool.at("depth_m").get<double>();
  in.tool_width_m = tool.at("bounds_max").at(1).get<double>() - tool.at("bounds_min").at(1).get<double>();
  in.dem_runs = static_cast<int>(runs.size());
  double dem_wall = 0;
  for (const auto& r : runs) {
    if (!r.summary.is_object()) continue;   // a lab run that did not finish
    const json& ws = r.summary.value("wall_seconds", json());
    if (ws.is_number()) dem_wall += ws.get<double>();
  }
  in.wall_seconds = wall;

  nlohmann::ordered_json v = assemble_validation(plan, in);
  v["dem_wall_seconds_summed"] = dem_wall;
  v["runs_cached"] = cached;
  nlohmann::ordered_json rl = nlohmann::ordered_json::array();
  for (const auto& r : runs)
    rl.push_back({{"label", r.label}, {"dir", fs::relative(r.dir, out).string()}, {"finished", r.error.empty()}});
  v["runs"] = rl;

  // figures of the field trench run
  fs::create_directories(out / "figures");
  std::vector<std::string> figures;
  const fs::path tdir = runs[0].dir / "out";
  for (const auto& p : runs[0].summary.value("pictures", json::array())) {
    const std::string f = p.get<std::string>();
    const bool want = f == "force.png" || f.rfind("profile_station_", 0) == 0 || f == "snapshot_end_side.png" ||
                      f == "snapshot_end_top.png" || f == "snapshot_end_section.png";
    if (!want || !fs::exists(tdir / f)) continue;
    fs::copy_file(tdir / f, out / "figures" / f, fs::copy_options::overwrite_existing);
    figures.push_back("figures/" + f);
  }
  write_file_atomic(out / "validation.json", v.dump(2) + "\n");
  write_file_atomic(out / "REPORT.md", validation_report(v, figures));
  for (const auto& q : v["field"])
    std::fprintf(stderr, "validate: %-13s field %8.2f %-2s  engine %s  (%s)\n", q["quantity"].get<std::string>().c_str(),
                 q["field"].get<double>(), q["unit"].get<std::string>().c_str(), q["engine"].dump().c_str(), q["error"].dump().c_str());
  const auto fails = validation_failures(v);
  for (const auto& f : fails) std::fprintf(stderr, "validate: outside the bound: %s\n", f.c_str());
  std::fprintf(stderr, "validate: bar %s; wrote %s/REPORT.md and validation.json (%.0f s)\n", fails.empty() ? "met" : "missed",
               out_dir.c_str(), wall);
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
