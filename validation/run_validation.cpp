#include "validation/run_validation.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "dem/hash.hpp"
#include "runs/run_cache.hpp"
#include "runs/run_output.hpp"

namespace trench::validation {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string slug(const std::string& s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
  return o;
}

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

}  // namespace

double trench_cost(const std::string& text) {
  const toml::table t = toml::parse(text);
  const double d = t.at_path("soil_bin.coarse_grain_diameter").value_or(t.at_path("soil_bin.particle_diameter_mean").value_or(2.5e-3));
  const double w = t.at_path("soil_bin.width").value_or(0.6), l = t.at_path("soil_bin.length").value_or(1.2);
  return 20 * (w / 0.5) * (l / 1.2) * std::pow(0.025 / d, 4);
}

ValidationRunList validation_runs(const ValidationPlan& plan) {
  ValidationRunList L;
  auto& runs = L.runs;
  const int nbins = L.bins = plan.trench_replicates;   // runs[0 .. nbins-1]: the field trench's bins, bin 1 (with pictures) first
  runs.push_back({"field trench" + std::string(nbins > 1 ? ", bin 1" : ""), "trench-field", trench_run_text(plan, nullptr), {"run"}, true});
  for (int b = 1; b < nbins; ++b)
    runs.push_back({"field trench, bin " + std::to_string(b + 1), "trench-field-bin" + std::to_string(b + 1), trench_run_text(plan, nullptr, b), {"run"}});
  for (const auto& v : plan.variants) runs.push_back({"trench: " + v.label, "trench-" + slug(v.label), trench_run_text(plan, &v), {"run"}});
  const std::string main_text = runs[0].text;
  L.layers = trench_layers(main_text);
  const auto& layers = L.layers;
  // lab runs: aor[L][r], verify[L][r] (shear at the verification stress, the lab case's own
  // conditions) and shear[L][r] (the Mohr-Coulomb stresses) index into runs
  L.aor.resize(layers.size());
  L.verify.resize(layers.size());
  L.shear.resize(layers.size());
  auto tag = [](int n, int r, bool label) {
    if (n <= 1) return std::string();
    return label ? ", run " + std::to_string(r + 1) : "-r" + std::to_string(r + 1);
  };
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const int nv = plan.verify_replicates, nm = plan.lab_replicates;
    const std::string& name = layers[l].name;
    for (int r = 0; r < nv; ++r) {
      L.aor[l].push_back(runs.size());
      runs.push_back({"angle of repose, " + name + tag(nv, r, true), "aor-" + slug(name) + tag(nv, r, false),
                      lab_run_text(plan, "aor", main_text, l, r), {"lab", "aor"}});
      L.verify[l].push_back(runs.size());
      runs.push_back({"shear verification, " + name + tag(nv, r, true), "shear-verify-" + slug(name) + tag(nv, r, false),
                      lab_run_text(plan, "shear", main_text, l, r, true), {"lab", "shear"}});
    }
    for (int r = 0; r < nm; ++r) {
      L.shear[l].push_back(runs.size());
      runs.push_back({"direct shear, " + name + tag(nm, r, true), "shear-" + slug(name) + tag(nm, r, false),
                      lab_run_text(plan, "shear", main_text, l, r), {"lab", "shear"}, false,
                      static_cast<double>(plan.normal_stress_kPa.size())});
    }
  }
  for (auto& r : runs) {
    if (r.args_head[0] == "run") r.cost = trench_cost(r.text);
    else r.may_fail = true;
  }
  return L;
}

fs::path validation_run_dir(const fs::path& out, const ValidationRun& r) {
  const std::string key = r.text + (r.pictures ? "\npictures" : "") + "\n" TRENCH_VERSION;
  return out / "runs" / (r.name + "-" + dem::fnv1a_hex(key).substr(0, 12));
}

std::vector<ValidationRunResult> run_validation_runs(const ValidationRunList& list, const fs::path& out, int workers,
                                                     const fs::path& exe, const std::string& plan_path, double& wall_seconds) {
  const auto& runs = list.runs;
  std::vector<ValidationRunResult> res(runs.size());
  std::vector<runs::CachedJob> jobs;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ValidationRun& r = runs[i];
    res[i].dir = validation_run_dir(out, r);
    std::vector<std::string> args = r.args_head;
    for (const std::string& a : {std::string("--case"), (res[i].dir / "case.toml").string(), std::string("--out"),
                                 (res[i].dir / "out").string(), std::string("--threads"), std::string("1")})
      args.push_back(a);
    if (!r.pictures) args.push_back("--no-pictures");
    jobs.push_back({r.label, res[i].dir, r.text, args, r.cost, r.may_fail});
  }
  int cached = 0;
  std::vector<std::size_t> todo;
  std::vector<runs::CachedRun> cr = runs::resolve_cached(jobs, todo, [&](std::size_t i, const runs::CachedRun& c, const std::string&) {
    ++cached;
    res[i].cached = true;
    if (c.state == runs::RunState::not_finished) {   // did not finish before: not re-run
      res[i].error = c.error;
      std::fprintf(stderr, "validate: %s: did not finish before (%s), left out\n", runs[i].label.c_str(), c.error.c_str());
      return;
    }
    res[i].summary = read_json(res[i].dir / "out" / "summary.json");
    std::fprintf(stderr, "validate: %s: cached (%s)\n", runs[i].label.c_str(), res[i].dir.c_str());
  });
  std::fprintf(stderr, "validate: %s: %zu DEM runs (%d cached), %d at once, one thread each; cache %s\n", plan_path.c_str(),
               runs.size(), cached, workers, (out / "runs").c_str());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> failed;
  runs::run_pending(exe, jobs, todo, workers, cr, [&](std::size_t i, const runs::CachedRun& c, const std::string& progress) {
    const ValidationRun& r = runs[i];
    const fs::path log = res[i].dir / "log.txt";
    if (c.state == runs::RunState::not_finished) {
      res[i].error = c.error;
      std::fprintf(stderr, "validate: %s did not finish, left out of its mean: %s (%s) %s\n", r.label.c_str(), c.error.c_str(),
                   log.c_str(), progress.c_str());
      return;
    }
    if (c.state == runs::RunState::failed) {
      failed.push_back(r.label + " (" + (c.interrupted ? "interrupted, " : "") + "see " + log.string() + ")");
      std::fprintf(stderr, "validate: %s %s (%s) %s\n", r.label.c_str(), c.interrupted ? "INTERRUPTED" : "FAILED", log.c_str(),
                   progress.c_str());
      return;
    }
    res[i].summary = read_json(res[i].dir / "out" / "summary.json");
    std::fprintf(stderr, "validate: %s done %s\n", r.label.c_str(), progress.c_str());
  });
  if (!failed.empty()) {
    std::string m = "validate: " + std::to_string(failed.size()) + " DEM run(s) failed:";
    for (const auto& f : failed) m += "\n  " + f;
    throw std::runtime_error(m + "\n(the runs that finished are cached: rerun the same command to go on)");
  }
  wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

nlohmann::ordered_json validation_from_runs(const ValidationPlan& plan, const ValidationRunList& list,
                                           const std::vector<ValidationRunResult>& results, const fs::path& out, bool quick,
                                           double wall_seconds) {
  const auto& runs = list.runs;
  const auto& layers = list.layers;
  const int nbins = list.bins;
  ValidationInputs in;
  in.quick = quick;
  in.layers = layers;
  in.trench = results[0].summary;
  for (int b = 0; b < nbins; ++b) in.trench_bins.push_back(results[static_cast<std::size_t>(b)].summary);
  for (std::size_t k = 0; k < plan.variants.size(); ++k) in.variants.push_back(results[static_cast<std::size_t>(nbins) + k].summary);
  for (std::size_t L = 0; L < layers.size(); ++L) {
    std::vector<json> a, b, c;
    auto gather = [&](const std::vector<std::size_t>& idx, std::vector<json>& dst, const std::string& what) {
      for (std::size_t i : idx) {
        if (!results[i].error.empty()) {
          in.lab_not_finished.push_back(
              {{"run", runs[i].label}, {"dir", fs::relative(results[i].dir, out).string()}, {"error", results[i].error}});
          continue;
        }
        dst.push_back(results[i].summary);
      }
      if (dst.empty()) throw std::runtime_error("validate: no run of the " + what + " of layer " + layers[L].name + " finished");
    };
    gather(list.aor[L], a, "angle of repose");
    gather(list.shear[L], b, "Mohr-Coulomb shear tests");
    gather(list.verify[L], c, "shear verification");
    in.aor.push_back(mean_lab_summary(a, "aor", plan.verify_stress_kPa));
    in.shear.push_back(mean_lab_summary(b, "shear", plan.verify_stress_kPa));
    in.shear_verify.push_back(mean_lab_summary(c, "shear", plan.verify_stress_kPa));
  }
  const json& tool = in.trench.at("params").at("tool");
  in.tool_depth_m = tool.at("depth_m").get<double>();
  in.tool_width_m = tool.at("bounds_max").at(1).get<double>() - tool.at("bounds_min").at(1).get<double>();
  in.dem_runs = static_cast<int>(runs.size());
  double dem_wall = 0;
  int cached = 0;
  for (const auto& r : results) {
    cached += r.cached ? 1 : 0;
    if (!r.summary.is_object()) continue;   // a lab run that did not finish
    const json& ws = r.summary.value("wall_seconds", json());
    if (ws.is_number()) dem_wall += ws.get<double>();
  }
  in.wall_seconds = wall_seconds;

  nlohmann::ordered_json v = assemble_validation(plan, in);
  v["dem_wall_seconds_summed"] = dem_wall;
  v["runs_cached"] = cached;
  nlohmann::ordered_json rl = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < runs.size(); ++i)
    rl.push_back({{"label", runs[i].label}, {"dir", fs::relative(results[i].dir, out).string()}, {"finished", results[i].error.empty()}});
  v["runs"] = rl;
  return v;
}

void write_validation(const nlohmann::ordered_json& v, const std::vector<ValidationRunResult>& results, const fs::path& out) {
  // figures of the field trench run
  fs::create_directories(out / "figures");
  std::vector<std::string> figures;
  const fs::path tdir = results[0].dir / "out";
  for (const auto& p : results[0].summary.value("pictures", json::array())) {
    const std::string f = p.get<std::string>();
    const bool want = f == "force.png" || f.rfind("profile_station_", 0) == 0 || f == "snapshot_end_side.png" ||
                      f == "snapshot_end_top.png" || f == "snapshot_end_section.png";
    if (!want || !fs::exists(tdir / f)) continue;
    fs::copy_file(tdir / f, out / "figures" / f, fs::copy_options::overwrite_existing);
    figures.push_back("figures/" + f);
  }
  write_file_atomic(out / "validation.json", v.dump(2) + "\n");
  write_file_atomic(out / "REPORT.md", validation_report(v, figures));
}

nlohmann::ordered_json run_validation(const std::string& plan_path, const fs::path& out, int workers, bool quick, int bins,
                                      const fs::path& exe) {
  ValidationPlan plan = load_validation_plan(plan_path);
  if (bins > 0) {
    plan.trench_replicates = bins;
    plan.bins_from_command_line = true;
  }
  const int w = workers > 0 ? workers : plan.workers;
  fs::create_directories(out / "runs");
  const ValidationRunList list = validation_runs(plan);
  double wall = 0;
  const std::vector<ValidationRunResult> results = run_validation_runs(list, out, w, exe, plan_path, wall);
  nlohmann::ordered_json v = validation_from_runs(plan, list, results, out, quick, wall);
  write_validation(v, results, out);
  return v;
}

}  // namespace trench::validation
