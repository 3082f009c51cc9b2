#include "coupling/job/diagnose_job.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "case_io/trench_case.hpp"
#include "coupling/measurements.hpp"
#include "dem/bonds.hpp"
#include "dem/soil_bin.hpp"
#include "diagnosis/candidates.hpp"
#include "diagnosis/diagnose.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_synth.hpp"
#include "diagnosis/recording.hpp"
#include "diagnosis/residuals.hpp"
#include "diagnosis/scalars.hpp"
#include "runs/run_output.hpp"

namespace fs = std::filesystem;

namespace trench::jobs {
namespace {

using cases::read_text;

// The simulated run as the diagnosis sees it: the trace as synthesize records it, the surface at
// the recording's stations, the draft per layer.
diagnosis::SimResult sim_result(const coupling::TrenchRun& run, const coupling::TrenchResults& res,
                                const diagnosis::Recording& rec, const dem::SoilBinSpec& spec, double nominal) {
  const diagnosis::Recording r = diagnosis::recording_from_trench(run, res, nominal, "model", "");
  diagnosis::SimResult s;
  s.force.x = r.force.x;
  s.force.fx = r.force.fx;
  s.force.fz = r.force.fz;
  const auto& p = run.simulation().particles;
  for (double sx : rec.conditions.stations) {
    const coupling::Profile pr = coupling::surface_profile(p.x, p.radius, sx, run.profile_options());
    diagnosis::StationProfile sp;
    sp.station_x = sx;
    sp.y = pr.y;
    sp.z = pr.z;
    s.profiles.push_back(std::move(sp));
  }
  for (const auto& [layer, f] : res.layer_force) {
    const std::string name = layer >= 0 && layer < static_cast<int>(spec.layers.size()) ? spec.layers[layer].name
                                                                                        : "layer " + std::to_string(layer);
    s.layer_draft[name] = -f.x();
  }
  return s;
}

// The settled bin of `spec`, built and saved at `path`.
void build_bin(const dem::SoilBinSpec& spec, const fs::path& path, const char* what) {
  dem::Simulation sim;
  std::unique_ptr<dem::BondModel> bonds;
  if (spec.form_bonds) bonds = std::make_unique<dem::BondModel>(sim, spec.seed);
  std::fprintf(stderr, "diagnose: building the %s soil bin (%g x %g x %g m, seed %llu)\n", what, spec.length, spec.width,
               spec.depth, static_cast<unsigned long long>(spec.seed));
  const dem::SoilBinReport rep = dem::build_soil_bin(spec, sim, bonds.get(), {});
  dem::save_soil_bin(path.string(), sim, bonds.get(), spec);
  std::fprintf(stderr, "diagnose: %s soil bin: %zu particles, %.1f s\n", what, rep.particles, rep.wall_seconds);
}

// One trench run of the base case with `settings` from the saved bin `bin`, in
// out_dir/runs/run_NNN (calls counts them); `take` reads the finished run.
void run_candidate(const cases::TrenchCase& base, const std::string& source, const std::vector<diagnosis::EffectSetting>& settings,
                   const fs::path& bin, const fs::path& out_dir, const std::string& what, int& calls,
                   const std::function<void(const coupling::TrenchRun&, const coupling::TrenchResults&)>& take,
                   const DiagnoseHooks& hooks) {
  TrenchJob job = hooks.new_job();
  job.c = base;
  job.c.soil_bin_file = bin.string();
  for (const auto& s : settings) job.c.effects.push_back(diagnosis::make_effect(s.name, s.params));
  job.source = source;
  char name[32];
  std::snprintf(name, sizeof name, "run_%03d", calls++);
  job.out_dir = (out_dir / "runs" / name).string();
  job.pictures = false;
  bool got = false;
  job.on_finish = [&](const coupling::TrenchRun& run, const coupling::TrenchResults& res, const nlohmann::json&) {
    take(run, res);
    got = true;
  };
  std::string label = what;
  for (const auto& s : settings) label += (label.empty() ? "" : " + ") + diagnosis::make_effect(s.name, s.params).text();
  std::fprintf(stderr, "diagnose: simulation %d: %s\n", calls, label.empty() ? "base model" : label.c_str());
  const int rc = run_trench_job(job);
  if (rc != 0 || !got) throw std::runtime_error("diagnose: a candidate simulation did not complete (" + std::string(name) + ")");
}

// The scalars of a finished run: the data-zone mean draft with its AR(1) standard error (the
// trace as synthesize records it), the width and ridge over the valid stations (sd / sqrt(n)).
diagnosis::ScalarSim scalar_sim(const coupling::TrenchRun& run, const coupling::TrenchResults& res, double nominal) {
  diagnosis::ScalarSim s;
  const diagnosis::Recording r = diagnosis::recording_from_trench(run, res, nominal, "model", "");
  std::vector<double> zone;
  for (std::size_t k = 0; k < r.force.size(); ++k)
    if (r.force.x[k] >= r.conditions.zone_x0 && r.force.x[k] <= r.conditions.zone_x1) zone.push_back(r.force.fx[k]);
  double se = NAN;
  if (zone.size() >= 8) {
    double mean = 0;
    for (double v : zone) mean += v;
    mean /= static_cast<double>(zone.size());
    std::vector<double> dev;
    for (double v : zone) dev.push_back(v - mean);
    se = std::sqrt(diagnosis::variance_of_mean(diagnosis::estimate_noise_null(dev), dev.size()));
  }
  s.q["draft_force_N"] = {res.draft, se, static_cast<int>(zone.size())};
  auto over_stations = [&](auto get, double scale) {
    std::vector<double> v;
    for (const auto& st : res.stations)
      if (st.measure.valid && std::isfinite(get(st.measure))) v.push_back(scale * get(st.measure));
    diagnosis::ScalarValue out{NAN, NAN, static_cast<int>(v.size())};
    if (v.empty()) return out;
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    out.value = m;
    out.se = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size())) : NAN;
    return out;
  };
  s.q["trench_width_mm"] = over_stations([](const coupling::ProfileMeasure& p) { return p.width; }, 1e3);
  s.q["ridge_height_mm"] = over_stations([](const coupling::ProfileMeasure& p) { return p.ridge_height; }, 1e3);
  return s;
}

// fit.csv: the recording, the base model and the final model on the recording's samples.
std::string fit_csv(const diagnosis::Recording& rec, const diagnosis::Diagnosis& d) {
  std::ostringstream os;
  os.precision(10);
  os << "kind,position_m,station_x_m,recorded,base,fitted\n";
  const auto a = diagnosis::align_force(rec, d.base.force);
  const auto b = diagnosis::align_force(rec, d.final_model.force);
  for (std::size_t k = 0; k < a.size(); ++k)
    os << "draft_N," << a.x[k] << ",," << a.fx_rec[k] << "," << a.fx_sim[k] << "," << b.fx_sim[k] << "\n";
  const auto pa = diagnosis::align_profiles(rec, d.base.profiles);
  const auto pb = diagnosis::align_profiles(rec, d.final_model.profiles);
  for (std::size_t s = 0; s < pa.size(); ++s)
    for (std::size_t k = 0; k < pa[s].y.size(); ++k)
      os << "surface_m," << pa[s].y[k] << "," << pa[s].station_x << "," << pa[s].z_rec[k] << "," << pa[s].z_sim[k] << ","
         << pb[s].z_sim[k] << "\n";
  return os.str();
}

// The base case of a diagnosis, checked (no effects on, known --effects), with its source text;
// warns when its speed or depth differ from the recording's.
cases::TrenchCase load_base(const DiagnoseOptions& o, double rec_speed, double rec_depth, std::string& source) {
  cases::TrenchCase base;
  cases::load_trench_case(o.case_path, base);
  source = read_text(o.case_path);
  if (o.threads > 0) base.spec.threads = o.threads;
  if (!base.effects.empty())
    throw std::invalid_argument(o.case_path + ": [[effects]]: the base case of a diagnosis must not switch effects on "
                                "(they are what the diagnosis tries)");
  for (const std::string& e : o.effects)
    if (!diagnosis::find_effect(e))
      throw std::invalid_argument("diagnose: --effects: unknown effect '" + e + "' (known: " + diagnosis::effect_names() + ")");
  const double nominal = base.run.field_speed;
  if (std::abs(nominal - rec_speed) > 1e-3 * nominal)
    std::fprintf(stderr, "diagnose: warning: the case's speed %.4g m/s differs from the recording's nominal %.4g m/s\n", nominal,
                 rec_speed);
  if (std::abs(base.run.depth - rec_depth) > 1e-3)
    std::fprintf(stderr, "diagnose: warning: the case's tool depth %.4g m differs from the recording's %.4g m\n", base.run.depth,
                 rec_depth);
  return base;
}

// The settled bin: the case's soil_bin_file, or built once into OUT/soil_bin.bin. Absolute path.
fs::path base_bin(const cases::TrenchCase& base, RunOutput& out) {
  fs::path bin_path = base.soil_bin_file;
  if (bin_path.empty()) {
    bin_path = out.file("soil_bin.bin");
    build_bin(base.spec, bin_path, "base");
  }
  return fs::absolute(bin_path);
}

// Replicate j's bin (j = 1, 2, ...): the base case's on seed + replicate_seed_offset(j), built
// into OUT/soil_bin_replicate.bin (j = 1) or OUT/soil_bin_replicate_J.bin (absolute path); `label`
// names its run.
fs::path replicate_bin(const cases::TrenchCase& base, RunOutput& out, std::string& label, int j = 1) {
  dem::SoilBinSpec rs = base.spec;
  rs.seed = base.spec.seed + replicate_seed_offset(j);
  const std::string file = j == 1 ? std::string("soil_bin_replicate.bin") : "soil_bin_replicate_" + std::to_string(j) + ".bin";
  const fs::path path = fs::absolute(out.file(file));
  build_bin(rs, path, "replicate");
  label = "replicate " + std::to_string(j) + " of the base model (bin seed " + std::to_string(rs.seed) + ")";
  return path;
}

// The candidates' options from the base case: tool depth, layer bottoms, bonds, --effects.
diagnosis::CandidateOptions candidate_options(const cases::TrenchCase& base, const DiagnoseOptions& o) {
  diagnosis::CandidateOptions copt;
  copt.tool_depth = base.run.depth;
  for (const auto& L : base.spec.layers) copt.layer_bottoms.push_back(L.bottom);
  copt.only = o.effects;
  copt.bonds = base.spec.form_bonds;
  return copt;
}

// A scalar recording (diagnosis/scalars.hpp): the base model, its replicate on a bin of another
// seed (always: with three numbers the noise has no other source), one probe per candidate and a
// check of the best consistent ones.
int run_diagnose_scalars(const DiagnoseOptions& o, const DiagnoseHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  const diagnosis::ScalarRecording rec = diagnosis::load_scalar_recording(o.recording_dir);
  std::string source;
  const cases::TrenchCase base = load_base(o, rec.nominal_speed, rec.depth, source);
  const double nominal = base.run.field_speed;
  RunOutput out(o.out_dir);
  const fs::path bin = base_bin(base, out);
  int calls = 0;
  auto run_from = [&](const std::vector<diagnosis::EffectSetting>& settings, const fs::path& b, const std::string& what) {
    diagnosis::ScalarSim r;
    run_candidate(base, source, settings, b, out.dir(), what, calls,
                  [&](const coupling::TrenchRun& run, const coupling::TrenchResults& res) { r = scalar_sim(run, res, nominal); },
                  hooks);
    return r;
  };
  std::vector<diagnosis::ScalarSim> replicates;
  for (int j = 1; j < o.replicates; ++j) {
    std::string label;
    const fs::path rep_bin = replicate_bin(base, out, label, j);
    replicates.push_back(run_from({}, rep_bin, label));
    std::error_code ec;   // each replicate bin is used once: not kept beside the result
    if (j > 1) fs::remove(rep_bin, ec);
  }

  const diagnosis::CandidateOptions copt = candidate_options(base, o);
  diagnosis::Recording none;   // no trace: the candidates' placement sees nothing located and no speed column
  none.conditions.depth = rec.depth;
  none.conditions.nominal_speed = rec.nominal_speed;
  const auto candidates = diagnosis::default_candidates(none, copt);
  diagnosis::ScalarDiagnosis d = diagnosis::diagnose_scalars(
      rec, [&](const std::vector<diagnosis::EffectSetting>& s) { return run_from(s, bin, ""); }, replicates, candidates);
  d.simulations += static_cast<int>(replicates.size());   // the replicates
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic(out.file("diagnosis.json"), diagnosis::scalar_diagnosis_json(rec, d));
  write_file_atomic(out.file("REPORT.md"), diagnosis::scalar_diagnosis_report_md(rec, d));
  out.commit();
  int consistent = 0;
  for (const auto& c : d.candidates) consistent += c.consistent ? 1 : 0;
  std::fprintf(stderr, "diagnose: scalar recording: %d consistent candidate(s), none accepted (see REPORT.md); %d simulations, %.0f s; wrote %s\n",
               consistent, d.simulations, d.seconds, o.out_dir.c_str());
  return 0;
}

}  // namespace

int run_diagnose(const DiagnoseOptions& o, const DiagnoseHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.case_path.empty() || o.recording_dir.empty() || o.out_dir.empty())
    throw std::invalid_argument("diagnose: --case, --recording and --out are required");
  if (o.replicates < 2)
    throw std::invalid_argument("diagnose: --replicates must be at least 2 (the base run and one replicate), got " +
                                std::to_string(o.replicates));
  if (o.ensemble < 1 || o.ensemble > 16)
    throw std::invalid_argument("diagnose: --ensemble must lie in [1, 16], got " + std::to_string(o.ensemble));
  if (diagnosis::is_scalar_recording(o.recording_dir)) {
    if (o.ensemble != 1)
      throw std::invalid_argument("diagnose: --ensemble is for recordings with a trace; a scalar recording (" + o.recording_dir +
                                  ") takes --replicates");
    return run_diagnose_scalars(o, hooks);
  }
  if (o.replicates != 2)
    throw std::invalid_argument("diagnose: --replicates " + std::to_string(o.replicates) +
                                ": only a scalar recording takes more than one replicate (a recording with a trace uses one, "
                                "the null of its residual; " + o.recording_dir + " has a trace)");
  const diagnosis::Recording rec = diagnosis::load_recording(o.recording_dir);
  std::string source;
  const cases::TrenchCase base = load_base(o, rec.conditions.nominal_speed, rec.conditions.depth, source);
  const double nominal = base.run.field_speed;

  RunOutput out(o.out_dir);
  // 1. the settled bin, once (and a second one of another seed for the replicate)
  const fs::path bin_abs = base_bin(base, out);

  // 2. the simulator: one trench run per call, from a saved bin
  int calls = 0;
  auto run_from = [&](const std::vector<diagnosis::EffectSetting>& settings, const fs::path& bin, const std::string& what) {
    diagnosis::SimResult result;
    run_candidate(base, source, settings, bin, out.dir(), what, calls,
                  [&](const coupling::TrenchRun& run, const coupling::TrenchResults& res) {
                    result = sim_result(run, res, rec, base.spec, nominal);
                  },
                  hooks);
    return result;
  };
  diagnosis::Simulator simulate = [&](const std::vector<diagnosis::EffectSetting>& settings) {
    return run_from(settings, bin_abs, "");
  };

  // ensemble mode: K bins, every simulation the mean of one run on each, the base's K runs the null
  std::vector<fs::path> bins{bin_abs};
  std::vector<diagnosis::SimResult> members;
  double ensemble_seconds = 0;
  if (o.ensemble > 1) {
    const auto e0 = std::chrono::steady_clock::now();
    for (int j = 1; j < o.ensemble; ++j) {
      std::string label;
      bins.push_back(replicate_bin(base, out, label, j));
    }
    for (std::size_t j = 0; j < bins.size(); ++j)
      members.push_back(run_from({}, bins[j], "base model, bin " + std::to_string(j + 1) + " of " + std::to_string(bins.size())));
    ensemble_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
    simulate = [&](const std::vector<diagnosis::EffectSetting>& settings) {
      std::vector<diagnosis::SimResult> runs;
      for (const fs::path& b : bins) runs.push_back(run_from(settings, b, ""));
      return diagnosis::mean_result(runs);
    };
  }

  // 3. the replicate: the base model on a bin of another seed, for the noise of the comparison
  diagnosis::SimResult replicate;
  double replicate_seconds = 0;
  if (o.replicate && o.ensemble == 1) {
    const auto r0 = std::chrono::steady_clock::now();
    std::string label;
    const fs::path rep_bin = replicate_bin(base, out, label);
    replicate = run_from({}, rep_bin, label);
    replicate_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  }

  const diagnosis::CandidateOptions copt = candidate_options(base, o);
  std::vector<std::string> skipped;
  const auto candidates = diagnosis::default_candidates(rec, copt, &skipped);
  for (const auto& s : skipped) std::fprintf(stderr, "diagnose: warning: effect '%s' has no candidate entry, skipped\n", s.c_str());
  diagnosis::DiagnosisOptions dopt;
  dopt.max_rounds = o.max_rounds;
  if (o.ensemble > 1) {
    dopt.ensemble = &members;
    dopt.ensemble_seconds = ensemble_seconds;
  } else if (o.replicate) {
    dopt.replicate = &replicate;
    dopt.replicate_seconds = replicate_seconds;
  }
  const diagnosis::Diagnosis d = diagnosis::diagnose(rec, simulate, candidates, dopt);

  const std::string pictures_md = hooks.pictures_md(out.dir(), rec, d, o.pictures);
  write_file_atomic(out.file("diagnosis.json"), diagnosis::diagnosis_json(rec, d));
  write_file_atomic(out.file("REPORT.md"), diagnosis::diagnosis_report_md(rec, d) + pictures_md);
  write_file_atomic(out.file("fit.csv"), fit_csv(rec, d));
  out.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "diagnose: %zu effect(s) accepted, %zu rejected; %d simulations, %.0f s; wrote %s\n", d.accepted.size(),
               d.rejected.size(), d.simulations, secs, o.out_dir.c_str());
  return 0;
}

}  // namespace trench::jobs
