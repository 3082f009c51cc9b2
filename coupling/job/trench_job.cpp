#include "coupling/job/trench_job.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "case_io/soil_bin_case.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "dem/soil_bin.hpp"
#include "diagnosis/effects.hpp"
#include "runs/progress.hpp"
#include "runs/run_estimate.hpp"
#include "runs/run_output.hpp"
#include "runs/summary.hpp"
#include "tool/mesh.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace trench::jobs {

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_in_output = 0;   // writing the outputs: a stop is noted only
extern "C" void on_signal(int) { g_stop = 1; }

void put_block(std::string& b, const std::string& s) {
  const std::uint64_t n = s.size();
  b.append(reinterpret_cast<const char*>(&n), sizeof n);
  b += s;
}
std::string get_block(const std::string& b, std::size_t& pos) {
  std::uint64_t n = 0;
  if (pos + sizeof n > b.size()) throw std::runtime_error("checkpoint extra section truncated");
  std::memcpy(&n, b.data() + pos, sizeof n);
  pos += sizeof n;
  if (n > b.size() - pos) throw std::runtime_error("checkpoint extra section truncated");
  std::string s = b.substr(pos, n);
  pos += n;
  return s;
}

json vec_json(const dem::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

tool::LoadedMesh load_tool_mesh(const TrenchJob& o, const cases::TrenchCase& c, std::string& label) {
  tool::MeshLoadOptions mo;
  mo.unit_scale = c.mesh_scale;
  mo.density = c.run.tool_density;
  if (!c.mesh.empty()) {
    label = c.mesh;
    return tool::load_mesh(c.mesh, mo);
  }
  // the default shovel (embedded in the binary: meshes/shovel_default.stl at build time)
  label = o.default_mesh_label;
  fs::path tmp = fs::temp_directory_path() / ("trench_shovel_" + std::to_string(::getpid()) + ".stl");
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(reinterpret_cast<const char*>(o.default_mesh_stl.data()), static_cast<std::streamsize>(o.default_mesh_stl.size()));
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  try {
    tool::LoadedMesh m = tool::load_mesh(tmp.string(), mo);
    fs::remove(tmp);
    return m;
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
}

json params_json(const cases::TrenchCase& c, const std::string& mesh_label, const tool::MeshReport& mr) {
  const auto& p = c.run;
  json j;
  j["tool"] = {{"mesh", mesh_label},       {"unit_scale", c.mesh_scale},    {"depth_m", p.depth},
               {"density", p.tool_density}, {"triangles", mr.triangles},      {"mass_kg", mr.solid ? mr.solid->mass : 0.0},
               {"bounds_min", vec_json(mr.bounds.min())}, {"bounds_max", vec_json(mr.bounds.max())}};
  j["track"] = {{"field_speed_m_s", p.field_speed}, {"speed_kmh", p.field_speed * 3.6}, {"start_x_m", p.start_x},
                {"accel_distance_m", p.accel_distance}, {"hold_distance_m", p.hold_distance},
                {"decel_distance_m", p.decel_distance}, {"settle_after_s", p.settle_after},
                {"sample_interval_s", p.sample_interval}, {"escape_height_m", p.escape_height},
                {"substeps", p.substeps}, {"joint_erp", p.joint_erp}};
  j["measure"] = {{"stations", p.stations}, {"seed", p.station_seed}, {"half_window_m", p.station_half_window},
                  {"bin_width_m", p.profile_bin_width}, {"ridge_search_m", p.ridge_search}, {"wall_margin_m", p.wall_margin}};
  j["soil_bin_file"] = c.soil_bin_file;
  j["soil_bin"] = {{"length_m", c.spec.length},          {"width_m", c.spec.width},
                   {"depth_m", c.spec.depth},            {"mean_diameter_m", c.spec.mean_diameter()},
                   {"std_diameter_m", c.spec.std_diameter()}, {"form_bonds", c.spec.form_bonds}};
  return j;
}

// One applied effect for summary.json: its name, parameters, description and what it changed.
json effect_json(const diagnosis::AppliedEffect& a) {
  json params = json::object(), changed = json::object();
  for (const auto& p : a.effect.def->params) params[p.name] = a.effect[p.name];
  for (const auto& [k, v] : a.report.numbers) changed[k] = num(v);
  return {{"name", a.effect.name()}, {"text", a.effect.text()},        {"description", a.effect.def->description},
          {"changes", a.effect.def->changes}, {"params", params}, {"result", changed}, {"notes", a.report.notes}};
}

// --- the stages of run_trench_job, in order ---

// 1. what must hold before anything is written: no resume of a run with effects, the display for
// the pictures, and (a bin to build) its size, printed and refused beyond the memory available
void check_job(const TrenchJob& o, const cases::TrenchCase& c, bool pictures) {
  if (o.resume && !c.effects.empty())
    throw std::runtime_error("--resume: a run with [[effects]] cannot be resumed (its effects changed the materials of "
                             "the saved state); run it again without --resume");
  if (pictures && o.ensure_display) o.ensure_display();
  if (!o.resume && c.soil_bin_file.empty()) {
    const auto& r = c.run;
    const double travel_s = (2 * r.accel_distance + r.hold_distance + 2 * r.decel_distance) / r.field_speed + r.settle_after;
    check_soil_bin_fits(c.spec, travel_s, o.allow_large, "run");
  }
}

// 2. the work folder: everything goes to DIR.partial (with the checkpoint), renamed to DIR when
// complete. Nothing that is not a run of this program is removed or replaced (runs/run_output.hpp).
struct Work {
  fs::path final_dir, work, ckpt;
};
// false: --resume found the run complete already (nothing to do)
bool prepare_work(const TrenchJob& o, Work& w) {
  w.final_dir = o.out_dir;
  w.work = w.final_dir.string() + ".partial";
  w.ckpt = w.work / "checkpoint.bin";
  const fs::path& final_dir = w.final_dir;
  const fs::path& work = w.work;
  const fs::path& ckpt = w.ckpt;
  check_output_target(final_dir);
  if (o.resume) {
    if (!fs::exists(ckpt)) {
      if (!fs::exists(work) && fs::exists(final_dir / "summary.json")) {
        std::fprintf(stderr, "run: --resume: %s is complete already (nothing to resume)\n", final_dir.c_str());
        return false;
      }
      throw std::runtime_error("--resume: no checkpoint " + ckpt.string() + " (run without --resume to start afresh)");
    }
    ensure_writable_folder(work);
  } else {
    if (fs::exists(fs::symlink_status(work))) {
      if (!fs::exists(ckpt) && !replaceable_output(work))
        throw std::runtime_error(work.string() + " exists and is not an unfinished run of trench-simulation (no checkpoint.bin, " +
                                 kRunMarker + " or summary.json in it); it is left alone: choose another --out or move it away");
      std::fprintf(stderr, "run: removing the unfinished run %s (use --resume to continue it)\n", work.c_str());
      fs::remove_all(work);
    }
    ensure_writable_folder(work);
    mark_run_folder(work);
  }
  return true;
}

// 3. the soil bin: restored from the checkpoint (--resume), loaded from [trench] soil_bin_file, or
// built; returns its report for summary.json and (resume) the run's saved state
struct Bin {
  json report;
  std::string run_state;
};
Bin set_up_bin(const TrenchJob& o, const cases::TrenchCase& c, const Work& w, dem::Simulation& sim, dem::BondModel* bonds) {
  Bin b;
  const auto& spec = c.spec;
  const fs::path& ckpt = w.ckpt;
  std::fprintf(stderr, "run: soil bin %g x %g x %g m, %zu layers, particle diameter %.3g mm%s, %d thread(s)\n", spec.length,
               spec.width, spec.depth, spec.layers.size(), 1e3 * spec.mean_diameter(),
               spec.coarse_grain_diameter > 0 ? " (coarse grained)" : "", spec.threads);
  if (o.resume) {
    dem::setup_soil_bin(spec, sim);
    const std::string extra = dem::read_checkpoint(ckpt.string(), "trench-run", sim);
    std::size_t pos = 0;
    const std::string magic = get_block(extra, pos);
    if (magic == "trench-run-1")
      throw std::runtime_error(ckpt.string() + ": a checkpoint of an older version, which did not save the rigid world and "
                                               "the tool's contact history (its resume was not exact); run the case again "
                                               "without --resume");
    if (magic != "trench-run-2") throw std::runtime_error(ckpt.string() + ": not a trench-run checkpoint of this version");
    b.report = json::parse(get_block(extra, pos));
    const std::string bond_state = get_block(extra, pos);
    if (bonds) bonds->deserialize(bond_state);
    b.run_state = get_block(extra, pos);
    const json meta = json::parse(get_block(extra, pos));
    if (pos != extra.size()) throw std::runtime_error(ckpt.string() + ": trailing bytes in the trench-run section");
    const int saved_threads = meta.value("threads", 0);
    if (saved_threads != spec.threads)
      std::fprintf(stderr, "run: warning: the run was started with %d thread(s) and resumes with %d: the threaded sums "
                           "differ, so the result is close to but not bit for bit that of an uninterrupted run\n",
                   saved_threads, spec.threads);
    std::fprintf(stderr, "run: resuming from %s at t = %.4f s\n", ckpt.c_str(), sim.time);
  } else if (!c.soil_bin_file.empty()) {
    dem::load_soil_bin(c.soil_bin_file, spec, sim, bonds);
    b.report = {{"file", c.soil_bin_file}, {"layers", json::array()}};
    for (const auto& L : dem::measure_layers(spec, sim))
      b.report["layers"].push_back({{"name", L.name}, {"particles", L.particles}, {"bulk_density", L.bulk_density},
                                    {"solid_fraction", L.solid_fraction}, {"mean_coordination", L.mean_coordination}});
    std::fprintf(stderr, "run: loaded soil bin %s (%zu particles)\n", c.soil_bin_file.c_str(), sim.particles.size());
  } else {
    SoilBinProgressLines lines("soil bin: ", ", step cap", sim.params.dt, c.output.log_every);
    auto on_progress = [&](const dem::SoilBinProgress& p) {
      lines(p);
      if (g_stop) throw std::runtime_error("interrupted while building the soil bin (nothing to resume yet)");
    };
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const dem::SoilBinReport rep = dem::build_soil_bin(spec, sim, bonds, on_progress);
    lines.finish(sim.time, rep.settle_steps);
    b.report = cases::soil_bin_report_json(spec, rep);
    std::fprintf(stderr, "run: soil bin built: %zu particles, dt = %.3g s, %zu bonds, %.1f s\n", rep.particles, rep.dt,
                 rep.bonds_active, rep.wall_seconds);
  }
  return b;
}

// 4. the case's [[effects]] (diagnosis/effects.hpp), once the bin is ready and before the run;
// returns the tool's material
int apply_case_effects(cases::TrenchCase& c, dem::Simulation& sim, dem::BondModel* bonds, json& effects) {
  const auto& spec = c.spec;
  const int steel = sim.materials.find(spec.steel.name);
  if (steel < 0) throw std::runtime_error("the soil bin has no '" + spec.steel.name + "' material for the tool");
  effects = json::array();
  if (c.effects.empty()) return steel;
  diagnosis::TrenchSetup setup{sim, bonds, spec, c.run, steel, steel};
  for (const auto& a : diagnosis::apply_effects(c.effects, setup)) {
    effects.push_back(effect_json(a));
    std::fprintf(stderr, "run: effect %s applied\n", a.effect.text().c_str());
  }
  return setup.tool_material;
}

// One instant of the run as plain views for the pictures.
struct Frames {
  const dem::Simulation& sim;
  dem::BondModel* bonds;
  const coupling::TrenchRun& run;
  std::vector<double> damage;
  PictureFrame operator()() {
    PictureFrame f;
    f.x = sim.particles.x;
    f.v = sim.particles.v;
    f.r = sim.particles.radius;
    f.layer = sim.particles.layer;
    if (bonds) {
      damage = bonds->damage();
      f.damage = damage;
    }
    f.mesh = &run.mesh();
    f.pose = run.tool_pose();
    f.time = run.elapsed();
    return f;
  }
};

// 5. the run, with its snapshots and ParaView steps; false when interrupted (checkpoint written)
bool run_to_end(const TrenchJob& o, const cases::TrenchCase& c, const Work& w, dem::Simulation& sim, dem::BondModel* bonds,
                coupling::TrenchRun& run, TrenchJobPictures* pics, Frames& frame, const json& bin_json, const std::string& mesh_label) {
  // schedule of pictures
  std::vector<double> snap_t = c.output.snapshot_times;
  const double t_run = run.end_time() - run.start_time();
  if (snap_t.empty()) {
    const auto& pr = run.profile();
    const double t0 = pr.accel_end() - run.start_time(), t1 = pr.hold_end() - run.start_time();
    snap_t = {t0, 0.5 * (t0 + t1), t1};
  }
  std::vector<char> snap_done(snap_t.size(), 0);
  for (std::size_t k = 0; k < snap_t.size(); ++k)
    if (snap_t[k] < run.elapsed() - 1e-12) snap_done[k] = 1;   // taken before the interruption
  double next_pv = run.elapsed();
  if (pics && !o.resume) {
    pics->snapshots(frame(), "start", false);
  }
  if (pics && c.output.paraview_interval > 0 && o.resume) {
    // continue the series where it stopped: the next multiple of the interval
    next_pv = std::ceil(run.elapsed() / c.output.paraview_interval - 1e-9) * c.output.paraview_interval;
  }

  std::fprintf(stderr,
               "run: %zu particles, dt = %.3g s, tool %s (%.2f kg) at depth %.0f mm, %.2f km/h; track %.3f + %.3f + %.3f m, "
               "data zone x in [%.3f, %.3f] m, %.3f s of travel\n",
               sim.particles.size(), sim.params.dt, mesh_label.c_str(), run.partial().tool_mass, 1e3 * c.run.depth,
               3.6 * c.run.field_speed, c.run.accel_distance, c.run.hold_distance, c.run.decel_distance, run.zone_x0(),
               run.zone_x1(), t_run);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Progress prog("trench", t_run, c.output.log_every);
  const double dt = sim.params.dt;
  while (!run.done()) {
    run.step();
    const double te = run.elapsed();
    prog.update(te, run.steps());
    if (pics) {
      for (std::size_t k = 0; k < snap_t.size(); ++k)
        if (!snap_done[k] && te >= snap_t[k] - 0.5 * dt) {
          char tag[32];
          std::snprintf(tag, sizeof tag, "t%.3f", snap_t[k]);
          pics->snapshots(frame(), tag, false);
          snap_done[k] = 1;
        }
      if (c.output.paraview_interval > 0 && te >= next_pv - 0.5 * dt) {
        pics->paraview_step(frame());
        next_pv += c.output.paraview_interval;
      }
    }
    if (o.stop_after_steps > 0 && run.steps() >= o.stop_after_steps) g_stop = 1;
    // (right after particles escaped, the lists are rebuilt in the next step: save after it)
    if (g_stop && run.can_checkpoint() && !run.done()) {
      g_stop = 0;
      std::string extra;
      put_block(extra, "trench-run-2");
      put_block(extra, bin_json.dump());
      put_block(extra, bonds ? bonds->serialize() : std::string());
      put_block(extra, run.serialize_state());
      put_block(extra, json{{"threads", c.spec.threads}}.dump());
      dem::write_checkpoint(w.ckpt.string(), "trench-run", sim, extra);
      std::fprintf(stderr, "\nrun: interrupted at t = %.4f s of %.4f s: checkpoint written to %s; continue with --resume "
                           "(same options); %s is not written until the run completes\n",
                   te, t_run, w.ckpt.c_str(), w.final_dir.c_str());
      return false;
    }
  }
  prog.finish(run.elapsed(), run.steps());
  return true;
}

// 6. force.csv: the sensor and DEM forces of every step
void write_force_csv(const TrenchJob& o, const fs::path& work, const coupling::TrenchRun& run) {
  std::ostringstream os;
  os << "t_s,tool_x_m,sensor_fx_N,sensor_fy_N,sensor_fz_N,dem_fx_N,dem_fy_N,dem_fz_N\n";
  char b[320];
  for (const auto& s : run.trace()) {
    std::snprintf(b, sizeof b, "%.6f,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", s.t - run.start_time(), s.tool_x, s.sensor.x(),
                  s.sensor.y(), s.sensor.z(), s.soil.x(), s.soil.y(), s.soil.z());
    os << b;
  }
  write_file_atomic(work / "force.csv", os.str());
  if (o.raise_at_output > 0) std::raise(o.raise_at_output);   // tests: a signal while the outputs are written
}

// 7. profiles.csv: the surface before and after at every station
void write_profiles_csv(const fs::path& work, const coupling::TrenchResults& res) {
  std::ostringstream os;
  os << "station,station_x_m,y_m,z_m,z_before_m\n";
  char b[200];
  for (std::size_t k = 0; k < res.stations.size(); ++k) {
    const auto& s = res.stations[k];
    for (std::size_t i = 0; i < s.after.y.size(); ++i) {
      if (std::isnan(s.after.z[i])) continue;
      std::snprintf(b, sizeof b, "%zu,%.6f,%.6f,%.6f,%.6f\n", k + 1, s.after.station_x, s.after.y[i], s.after.z[i],
                    i < s.before.z.size() ? s.before.z[i] : NAN);
      os << b;
    }
  }
  write_file_atomic(work / "profiles.csv", os.str());
}

// 8. the end pictures: every view, the last ParaView step, the force and profile plots
std::vector<std::string> end_pictures(const cases::TrenchCase& c, const coupling::TrenchRun& run, const coupling::TrenchResults& res,
                                      TrenchJobPictures& pics, Frames& frame) {
  std::vector<std::string> png;
  const double sx = res.stations.empty() ? run.zone_x0() : res.stations.front().after.station_x;
  for (auto& f : pics.snapshots(frame(), "end", true, sx, c.run.station_half_window > 0 ? c.run.station_half_window : 0.02))
    png.push_back(f);
  if (c.output.paraview_interval >= 0) pics.paraview_step(frame());
  png.push_back(pics.force_plot(run, res));
  for (auto& f : pics.profile_plots(res)) png.push_back(f);
  return png;
}

// 9. summary.json
struct SummaryInputs {
  const cases::TrenchCase& c;
  const coupling::TrenchRun& run;
  coupling::TrenchResults& res;   // not const: layer_contacts is read with operator[]
  const dem::Simulation& sim;
  const dem::BondModel* bonds;
  const std::string& mesh_label;
  const tool::MeshReport& mesh_report;
  const json& effects_json;
  const json& bin_json;
  const std::vector<std::string>& png;
  bool resume, pictures;
  double wall_s;
  fs::path work;
};
json summary_json(const SummaryInputs& in) {
  const cases::TrenchCase& c = in.c;
  const auto& spec = c.spec;
  const coupling::TrenchRun& run = in.run;
  coupling::TrenchResults& res = in.res;
  const dem::Simulation& sim = in.sim;
  const dem::BondModel* bonds = in.bonds;
  const double wall_s = in.wall_s;
  const fs::path& work = in.work;
  const std::vector<std::string>& png = in.png;
  const bool pics = in.pictures;
  json j;
  j["version"] = TRENCH_VERSION;
  j["case"] = c.path;
  j["complete"] = true;
  j["draft_force_N"] = res.draft;
  j["draft_force_std_N"] = res.draft_std;
  j["vertical_force_N"] = res.vertical;
  j["vertical_force_std_N"] = res.vertical_std;
  j["trench_width_mm"] = num(1e3 * res.trench_width);
  j["ridge_height_mm"] = num(1e3 * res.ridge_height);
  j["ridge_height_left_mm"] = num(1e3 * res.ridge_left);
  j["ridge_height_right_mm"] = num(1e3 * res.ridge_right);
  j["trench_area_m2"] = num(res.trench_area);
  j["ridge_area_m2"] = num(res.ridge_area);
  j["ridge_to_trench_area"] = num(res.ridge_area / res.trench_area);
  j["valid_stations"] = res.valid_stations;
  j["stations"] = json::array();
  for (const auto& s : res.stations) {
    const auto& m = s.measure;
    j["stations"].push_back({{"x_m", s.after.station_x}, {"z0_mm", num(1e3 * s.z0)}, {"valid", m.valid},
                             {"trench_width_mm", num(1e3 * m.width)}, {"left_edge_m", num(m.left_edge)},
                             {"right_edge_m", num(m.right_edge)}, {"ridge_left_mm", num(1e3 * m.ridge_left)},
                             {"ridge_right_mm", num(1e3 * m.ridge_right)}, {"ridge_height_mm", num(1e3 * m.ridge_height)},
                             {"trench_area_m2", m.trench_area}, {"ridge_area_m2", m.ridge_area},
                             {"centre_height_mm", num(1e3 * m.centre_height)}});
  }
  j["data_zone"] = {{"x0_m", res.zone_x0},   {"x1_m", res.zone_x1},         {"t0_s", res.zone_t0 - run.start_time()},
                    {"t1_s", res.zone_t1 - run.start_time()}, {"steps", res.zone_steps}, {"samples", res.zone_samples}};
  j["sensor_vs_dem"] = {
      {"draft_sensor_N", res.draft},
      {"draft_dem_N", res.draft_dem},
      {"draft_relative_difference", res.draft_agreement},
      {"target", 0.02},
      {"within_target", res.draft_agreement <= 0.02},
      {"vertical_sensor_N", res.vertical},
      {"vertical_dem_N", res.vertical_dem},
      {"sensor_mean_N", vec_json(res.sensor.mean)},
      {"sensor_std_N", vec_json(res.sensor.std)},
      {"dem_mean_N", vec_json(res.soil.mean)},
      {"dem_std_N", vec_json(res.soil.std)},
      {"convention", "sensor = tractor on shovel (draft = +x); dem = contact-force sum of the soil on the tool"}};
  json per_layer = json::array();
  for (const auto& [L, f] : res.layer_force) {
    const std::string name = L >= 0 && L < static_cast<int>(spec.layers.size()) ? spec.layers[L].name : "none";
    per_layer.push_back({{"layer", L}, {"name", name}, {"force_N", vec_json(f)}, {"draft_N", -f.x()},
                         {"mean_contacts", res.layer_contacts[L]}});
  }
  j["tool_load_data_zone"] = {{"note", "means over the data zone of the soil force on the tool, world frame"},
                              {"total_N", vec_json(res.soil.mean)},
                              {"normal_elastic_N", vec_json(res.normal_elastic)},
                              {"normal_damping_N", vec_json(res.normal_damping)},
                              {"tangential_N", vec_json(res.tangential)},
                              {"mean_contacts", res.mean_contacts},
                              {"per_layer", per_layer}};
  j["particles"] = res.particles_end;
  j["particle_accounting"] = {{"start", res.particles_start},
                              {"end", res.particles_end},
                              {"escaped_through_top", res.escaped},
                              {"mass_start_kg", res.mass_start},
                              {"mass_end_kg", res.mass_end},
                              {"mass_escaped_kg", res.mass_escaped},
                              {"mass_balance_error_kg", res.mass_start - res.mass_end - res.mass_escaped}};
  j["steps"] = res.steps;
  j["dt"] = sim.params.dt;
  j["simulated_seconds"] = res.sim_time;
  j["wall_seconds"] = wall_s;
  j["resumed"] = in.resume;
  j["threads"] = sim.params.threads;
  j["tool_mass_kg"] = res.tool_mass;
  j["bonds"] = {{"formed", bonds ? bonds->formed() : 0}, {"broken", bonds ? bonds->broken() : 0},
                {"broken_by_separation", bonds ? bonds->broken_by_separation() : 0},
                {"active", bonds ? bonds->active() : 0}};
  j["params"] = params_json(c, in.mesh_label, in.mesh_report);
  j["effects"] = in.effects_json;
  j["soil_bin"] = in.bin_json;
  j["simulation"] = simulation_summary(sim);
  j["pictures"] = png;
  j["paraview"] = json::array();
  if (pics && fs::exists(work / "paraview"))
    for (const auto& e : fs::directory_iterator(work / "paraview"))
      if (e.path().extension() == ".pvd") j["paraview"].push_back("paraview/" + e.path().filename().string());
  return j;
}


}  // namespace

int run_trench_job(const TrenchJob& o) {
  const auto t_wall0 = std::chrono::steady_clock::now();
  cases::TrenchCase c = o.c;
  const bool pictures = o.pictures && c.output.pictures;
  check_job(o, c, pictures);
  Work w;
  if (!prepare_work(o, w)) return 0;

  std::string mesh_label;
  tool::LoadedMesh lm = load_tool_mesh(o, c, mesh_label);
  for (const auto& wn : lm.report.warnings) std::fprintf(stderr, "run: mesh warning: %s\n", wn.c_str());

  dem::Simulation sim;
  std::unique_ptr<dem::BondModel> bonds;
  if (c.spec.form_bonds) bonds = std::make_unique<dem::BondModel>(sim, c.spec.seed);
  const Bin bin_state = set_up_bin(o, c, w, sim, bonds.get());
  json effects_json;
  const int tool_material = apply_case_effects(c, sim, bonds.get(), effects_json);
  const auto& spec = c.spec;
  coupling::TrenchBin bin{spec.length, spec.width, spec.depth};
  if (o.parallel_min > 0) sim.params.parallel_min_particles = o.parallel_min;
  coupling::TrenchRun run(sim, lm.mesh, tool_material, bin, c.run);
  if (o.parallel_min > 0) run.set_tool_parallel_min_entries(o.parallel_min);
  if (o.resume) run.restore_state(bin_state.run_state);

  std::unique_ptr<TrenchJobPictures> pics;
  // a resumed run writes a second ParaView series (the first one, up to the interruption, stays)
  std::string series = "trench";
  if (o.resume) {
    for (int k = 1;; ++k) {
      series = "trench_resumed" + std::to_string(k);
      if (!fs::exists(w.work / "paraview" / (series + "_particles.pvd"))) break;
    }
  }
  if (pictures) pics = o.make_pictures(w.work, bin, c.output.image_width, c.output.image_height, series);
  Frames frame{sim, bonds.get(), run, {}};
  if (!run_to_end(o, c, w, sim, bonds.get(), run, pics.get(), frame, bin_state.report, mesh_label)) return 130;
  // From here on a SIGINT or SIGTERM is noted, not obeyed: the outputs take seconds, and a run
  // whose outputs are complete is worth more than a checkpoint to redo them from.
  g_in_output = 1;
  coupling::TrenchResults res = run.finish();

  write_force_csv(o, w.work, run);
  write_profiles_csv(w.work, res);
  std::vector<std::string> png;
  if (pics) png = end_pictures(c, run, res, *pics, frame);

  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  const json j = summary_json({c, run, res, sim, bonds.get(), mesh_label, lm.report, effects_json, bin_state.report, png, o.resume,
                               pics != nullptr, wall_s, w.work});
  if (o.on_finish) o.on_finish(run, res, j);
  write_file_atomic(w.work / "case.toml", o.source);
  write_file_atomic(w.work / "summary.json", j.dump(2) + "\n");
  // commit: the finished folder replaces an older run under the final name, which is removed only
  // once the new one is in place; the checkpoint goes last (a failed commit can still be resumed)
  commit_folder(w.work, w.final_dir);
  fs::remove(w.final_dir / "checkpoint.bin");
  std::fprintf(stderr,
               "run: draft %.1f N (std %.1f), vertical %.1f N; DEM sum %.1f N, sensor vs DEM %.2f %%; trench width %.0f mm, "
               "ridge height %.1f mm (%d of %zu stations); %zu particles, %zu escaped; %lld steps in %.1f s\n"
               "run: wrote %s\n",
               res.draft, res.draft_std, res.vertical, res.draft_dem, 100 * res.draft_agreement, 1e3 * res.trench_width,
               1e3 * res.ridge_height, res.valid_stations, res.stations.size(), res.particles_end, res.escaped, res.steps,
               wall_s, w.final_dir.c_str());
  const bool noted = g_stop != 0;
  g_in_output = 0;
  g_stop = 0;
  if (noted)
    std::fprintf(stderr, "run: a stop signal came while the outputs were being written: they were completed first, the run "
                         "in %s is complete\n",
                 w.final_dir.c_str());
  return 0;
}


}  // namespace trench::jobs
