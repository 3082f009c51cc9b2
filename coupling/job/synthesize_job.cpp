// The synthesize job (coupling/job/synthesize_job.hpp).
#include "coupling/job/synthesize_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "case_io/trench_case.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_synth.hpp"
#include "diagnosis/recording.hpp"
#include "runs/run_output.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace trench::jobs {

namespace {

// Offset of the synthetic bin's seed from the base's: seed = base + kSeedOffset + S.
constexpr std::uint64_t kSeedOffset = 1000;

using cases::read_text;

fs::path normal_abs(const fs::path& p) {
  fs::path a = fs::weakly_canonical(fs::absolute(p)).lexically_normal();
  if (a.filename().empty()) a = a.parent_path();
  return a;
}

// True when `p` is `dir` or lies below it.
bool inside(const fs::path& p, const fs::path& dir) {
  const fs::path a = normal_abs(p), d = normal_abs(dir);
  auto [di, ai] = std::mismatch(d.begin(), d.end(), a.begin(), a.end());
  return di == d.end();
}

}  // namespace

int run_synthesize_job(const SynthesizeOptions& o, TrenchJob job) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.case_path.empty()) throw std::invalid_argument("synthesize: --case BASE.toml is required");
  if (o.out_dir.empty()) throw std::invalid_argument("synthesize: --out DIR is required");
  if (!(std::isfinite(o.noise_force) && o.noise_force >= 0 && o.noise_force <= diagnosis::limits::kMaxForce))
    throw std::invalid_argument("synthesize: --noise-force: expected a standard deviation in [0, 1e6] N");
  if (!(std::isfinite(o.noise_profile_mm) && o.noise_profile_mm >= 0 && o.noise_profile_mm <= 1000))
    throw std::invalid_argument("synthesize: --noise-profile: expected a standard deviation in [0, 1000] mm");
  if (!o.reveal.empty() && inside(o.reveal, o.out_dir))
    throw std::invalid_argument("synthesize: --reveal " + o.reveal + " lies inside --out " + o.out_dir +
                                " (the truth must be kept apart from the recording)");
  if (!o.keep_run.empty() && (inside(o.keep_run, o.out_dir) || inside(o.out_dir, o.keep_run)))
    throw std::invalid_argument("synthesize: --keep-run " + o.keep_run + " and --out " + o.out_dir +
                                " must not contain each other (the run folder names the effects)");
  std::vector<diagnosis::Effect> added;
  for (const auto& t : o.effects) added.push_back(diagnosis::parse_effect(t));

  job.source = read_text(o.case_path);
  cases::load_trench_case(o.case_path, job.c);
  if (o.threads > 0) job.c.spec.threads = o.threads;
  const std::uint64_t base_seed = job.c.spec.seed;
  const std::uint64_t bin_seed = base_seed + kSeedOffset + o.seed;
  job.c.spec.seed = bin_seed;
  const std::string base_bin_file = job.c.soil_bin_file;
  job.c.soil_bin_file.clear();   // a bed of another seed: built afresh
  std::vector<diagnosis::Effect> base_effects = job.c.effects;
  for (const auto& e : added) job.c.effects.push_back(e);
  job.pictures = false;
  const double nominal_speed = job.c.run.field_speed;

  // the recording's name: a hash of everything that made it, revealing none of it
  std::string ident = job.source + "\n";
  for (const auto& e : job.c.effects) ident += e.text() + "\n";
  ident += std::to_string(o.seed) + " " + std::to_string(o.noise_force) + " " + std::to_string(o.noise_profile_mm);
  const std::string hash = diagnosis::fnv1a_hex(ident);
  const std::string name = "synthetic recording " + hash;
  const fs::path run_dir =
      o.keep_run.empty() ? fs::temp_directory_path() / ("trench_synthesize_" + std::to_string(::getpid()) + "_" + hash)
                         : fs::path(o.keep_run);
  job.out_dir = run_dir.string();

  std::optional<diagnosis::Recording> rec;
  json run_summary;
  job.on_finish = [&](const coupling::TrenchRun& run, const coupling::TrenchResults& res, const json& j) {
    rec = diagnosis::recording_from_trench(run, res, nominal_speed, name, "trench-simulation synthesize");
    run_summary = j;
  };
  std::fprintf(stderr, "synthesize: soil bin seed %llu (base %llu + %llu + %llu), %zu effect(s) added\n",
               static_cast<unsigned long long>(bin_seed), static_cast<unsigned long long>(base_seed),
               static_cast<unsigned long long>(kSeedOffset), static_cast<unsigned long long>(o.seed), added.size());
  int rc = 0;
  try {
    rc = run_trench_job(job);
  } catch (...) {
    if (o.keep_run.empty()) {
      std::error_code ec;
      fs::remove_all(run_dir, ec);
      fs::remove_all(run_dir.string() + ".partial", ec);
    }
    throw;
  }
  if (o.keep_run.empty()) {
    std::error_code ec;
    fs::remove_all(run_dir, ec);
    fs::remove_all(run_dir.string() + ".partial", ec);
  }
  if (rc != 0 || !rec) throw std::runtime_error("synthesize: the trench run did not complete (status " + std::to_string(rc) + ")");

  diagnosis::add_measurement_noise(*rec, o.noise_force, 1e-3 * o.noise_profile_mm, o.seed);
  diagnosis::write_recording(*rec, o.out_dir);

  if (!o.reveal.empty()) {
    json r;
    r["recording"] = fs::path(o.out_dir).lexically_normal().string();   // as given: no machine path
    r["recording_name"] = name;
    r["version"] = TRENCH_VERSION;
    r["base_case"] = o.case_path;
    r["base_soil_bin_file_not_used"] = base_bin_file;
    auto list = [](const std::vector<diagnosis::Effect>& v) {
      json a = json::array();
      for (const auto& e : v) {
        json p = json::object();
        for (const auto& d : e.def->params) p[d.name] = e[d.name];
        a.push_back({{"name", e.name()}, {"text", e.text()}, {"params", p}});
      }
      return a;
    };
    r["base_effects"] = list(base_effects);
    r["effects"] = list(added);
    r["effects_applied"] = run_summary.value("effects", json::array());
    r["soil_bin_seed"] = {{"base", base_seed}, {"used", bin_seed}, {"rule", "base seed + 1000 + --seed"}};
    r["noise"] = {{"force_sd_N", o.noise_force},
                  {"profile_sd_mm", o.noise_profile_mm},
                  {"seed", o.seed},
                  {"generator", "std::mt19937_64(seed), Box-Muller on 53-bit uniforms: fx, fz of each force row in "
                                "order, then profile z station by station"}};
    r["nominal_speed_m_s"] = nominal_speed;
    r["run"] = {{"draft_force_N", run_summary.value("draft_force_N", json(nullptr))},
                {"vertical_force_N", run_summary.value("vertical_force_N", json(nullptr))},
                {"trench_width_mm", run_summary.value("trench_width_mm", json(nullptr))},
                {"ridge_height_mm", run_summary.value("ridge_height_mm", json(nullptr))},
                {"field_speed_m_s", run_summary["params"]["track"].value("field_speed_m_s", json(nullptr))},
                {"particles", run_summary.value("particles", json(nullptr))},
                {"steps", run_summary.value("steps", json(nullptr))},
                {"wall_seconds", run_summary.value("wall_seconds", json(nullptr))}};
    const fs::path rf(o.reveal);
    if (rf.has_parent_path()) fs::create_directories(rf.parent_path());
    write_file_atomic(rf, r.dump(2) + "\n");
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "synthesize: wrote %s (%zu force samples, %zu stations) in %.1f s%s%s\n", o.out_dir.c_str(),
               rec->force.size(), rec->profiles.size(), wall, o.reveal.empty() ? "" : "; truth in ",
               o.reveal.c_str());
  return 0;
}

}  // namespace trench::jobs
