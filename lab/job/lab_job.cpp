// The lab jobs (lab/job/lab_job.hpp): a lab case to its run folder, one function per test.
#include "lab/job/lab_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "case_io/lab_case.hpp"
#include "runs/progress.hpp"
#include "runs/run_output.hpp"
#include "runs/interaction_json.hpp"
#include "runs/summary.hpp"

namespace trench::jobs {

namespace {

// The run's last files: the pictures in summary.json (or why there are none), summary.json and
// case.toml, then the folder committed (runs/run_output.hpp).
void commit_run(RunOutput& out, nlohmann::json& j, const LabPictureFiles& pics, const std::string& source) {
  j["pictures"] = pics.files;
  if (!pics.skipped.empty()) j["pictures_skipped"] = pics.skipped;
  write_file_atomic(out.file("summary.json"), j.dump(2) + "\n");
  write_file_atomic(out.file("case.toml"), source);
  out.commit();
}

nlohmann::json soil_json(const lab::LabSoil& s, const std::string& layer) {
  const auto& L = s.layer;
  // the keys the lab's summary has always written; any other where it differs from the paper
  // layer the soil starts from (runs/interaction_json.hpp)
  static constexpr const char* kKeys[] = {"restitution",           "static_friction",      "rolling_friction",
                                          "rolling_model",         "surface_energy",       "bond_normal_stiffness",
                                          "bond_shear_stiffness",  "bond_normal_strength", "bond_shear_strength",
                                          "bond_disk_scale",       "bond_contact_radius_factor",
                                          "bond_break_on_separation"};
  const dem::SoilLayerSpec paper = dem::SoilBinSpec::paper_layer(layer);
  auto pair = [&](const dem::InteractionParams& p, const dem::InteractionParams& from) {
    return trench::interaction_json(p, {kKeys, true}, &from);
  };
  return {{"layer", layer},
          {"source", "dem::SoilBinSpec::paper_layer(\"" + layer + "\") (Table 7, Table 1 centre) with the case's [lab.soil] overrides"},
          {"density_kg_m3", L.soil.density},
          {"shear_modulus_Pa", L.soil.shear_modulus},
          {"poisson", L.soil.poisson},
          {"soil_soil", pair(L.soil_soil, paper.soil_soil)},
          {"soil_steel", pair(L.soil_steel, paper.soil_steel)},
          {"diameter", {{"mean_m", s.mean_diameter()}, {"std_m", s.std_diameter()}, {"min_m", s.min_diameter()},
                        {"max_m", s.max_diameter()}, {"coarse_grained", s.coarse_grain_diameter > 0},
                        {"distribution", "normal truncated at mean +- " + std::to_string(s.truncation) + " std"}}},
          {"settling", {{"surface_energy_factor", s.settle_surface_energy_factor},
                        {"ke_threshold_J_per_particle", s.ke_threshold()}}},
          {"seed", s.seed}};
}

}  // namespace

int run_lab_aor_job(const std::string& case_path, const std::string& out_dir, int threads, const AorPictureFn& pictures) {
  cases::LabCase lc;
  cases::load_lab_case(case_path, lc, "aor");
  const std::string source = cases::read_text(case_path);
  lab::AorSpec& spec = lc.aor;
  if (threads > 0) spec.soil.threads = threads;
  std::fprintf(stderr, "lab aor: layer %s, tube %.4g m (%.1f d_max) filled %.4g m, lift %.4g m/s, d_mean %.3g mm\n",
               lc.layer.c_str(), spec.cylinder_diameter, spec.cylinder_diameter / spec.soil.max_diameter(),
               spec.fill_height, spec.lift_speed, 1e3 * spec.soil.mean_diameter());
  dem::Simulation sim;
  std::unique_ptr<Progress> prog;
  std::string stage;
  auto on = [&](const lab::AorProgress& p) {
    if (p.stage != stage) {
      if (prog) prog->finish(p.time, p.steps);
      stage = p.stage;
      prog = std::make_unique<Progress>("lab aor " + stage + " (" + std::to_string(sim.particles.size()) + " particles)",
                                        spec.soil.max_stage_steps * sim.params.dt);
    }
    prog->update(p.time, p.steps);
  };
  const lab::AorReport rep = lab::run_aor(spec, sim, on);
  if (prog) prog->finish(sim.time, rep.steps_rest);
  RunOutput out(out_dir);
  std::ostringstream sc, fc;
  sc << "plane,azimuth_deg,side,s_m,z_top_m,in_fit_window\n";
  fc << "plane,azimuth_deg,side,valid,extent_m,points_in_window,slope,intercept_m,r2,angle_deg\n";
  for (const auto& f : rep.pile.flanks) {
    std::size_t used = 0;
    for (std::size_t q = 0; q < f.s.size(); ++q) {
      sc << f.plane << ',' << f.azimuth_deg << ',' << f.side << ',' << f.s[q] << ',' << f.z[q] << ',' << int(f.used[q]) << '\n';
      used += f.used[q] ? 1 : 0;
    }
    fc << f.plane << ',' << f.azimuth_deg << ',' << f.side << ',' << int(f.valid) << ',' << f.extent << ',' << used << ','
       << f.line.slope << ',' << f.line.intercept << ',' << f.line.r2 << ',' << (f.valid ? f.angle_deg : NAN) << '\n';
  }
  write_file_atomic(out.file("surface.csv"), sc.str());
  write_file_atomic(out.file("flanks.csv"), fc.str());
  nlohmann::json j;
  j["case"] = lc.path;
  j["test"] = "angle of repose, lifted cylinder (Hao et al. 2025 Section 2.3.1)";
  j["angle_deg"] = rep.pile.angle_deg;
  j["angle_std_deg"] = rep.pile.angle_std_deg;
  j["valid_flanks"] = rep.pile.valid_flanks;
  nlohmann::json planes = nlohmann::json::array();
  for (std::size_t k = 0; k < rep.pile.plane_angle_deg.size(); ++k) {
    nlohmann::json pl = {{"azimuth_deg", 180.0 * k / spec.pile.planes}};
    pl["angle_deg"] = std::isfinite(rep.pile.plane_angle_deg[k]) ? nlohmann::json(rep.pile.plane_angle_deg[k]) : nlohmann::json();
    for (const auto& f : rep.pile.flanks)
      if (f.plane == static_cast<int>(k))
        pl[f.side > 0 ? "flank_plus_deg" : "flank_minus_deg"] = f.valid ? nlohmann::json(f.angle_deg) : nlohmann::json();
    planes.push_back(pl);
  }
  j["planes"] = planes;
  j["measurement"] = {
      {"planes", spec.pile.planes},
      {"slab_half_thickness_m", spec.pile.slab > 0 ? spec.pile.slab : spec.soil.mean_diameter()},
      {"bin_m", spec.pile.bin > 0 ? spec.pile.bin : spec.soil.mean_diameter()},
      {"fit_window", {spec.pile.fit_lo, spec.pile.fit_hi}},
      {"method",
       "vertical planes through the axis; per plane the particles within the slab, binned along the plane; surface = "
       "highest particle top per bin; a flank's radial extent R = outer edge of the last occupied bin before more than "
       "max_gap empty bins; least-squares line over the points with fit_lo R <= |s| <= fit_hi R; angle = atan(-slope); "
       "the angle of repose is the mean over the flanks"}};
  j["pile"] = {{"height_m", rep.pile.height}, {"mean_extent_m", rep.pile.mean_extent}};
  j["sizes"] = {{"cylinder_diameter_m", spec.cylinder_diameter},
                {"cylinder_height_m", rep.cylinder_height},
                {"fill_height_m", spec.fill_height},
                {"fill_height_settled_m", rep.fill_height_settled},
                {"cylinder_in_mean_diameters", rep.cylinder_diameters_mean},
                {"cylinder_in_max_diameters", rep.cylinder_diameters_max},
                {"rule", "cylinder diameter >= " + std::to_string(spec.min_diameters) + " d_max"}};
  j["lift"] = {{"speed_m_s", spec.lift_speed}, {"distance_m", rep.lift_distance}};
  j["soil"] = soil_json(spec.soil, lc.layer);
  j["particles"] = rep.particles;
  j["generated"] = rep.generated;
  j["steps"] = {{"total", rep.steps}, {"fill", rep.steps_fill}, {"lift", rep.steps_lift}, {"rest", rep.steps_rest}};
  j["rest"] = {{"ke_per_particle_J", rep.ke_per_particle}, {"threshold_J", rep.threshold}};
  j["wall_seconds"] = rep.wall_seconds;
  j["simulation"] = simulation_summary(sim);
  LabPictureFiles pics;
  if (pictures) pics = pictures(out.file(""), rep, "lab aor (" + lc.layer + ")");
  else pics.skipped = "--no-pictures";
  commit_run(out, j, pics, source);
  std::fprintf(stderr, "lab aor: %zu particles, %lld steps, %.1f s: angle of repose %.2f +- %.2f deg (%d flanks)\n",
               rep.particles, rep.steps, rep.wall_seconds, rep.pile.angle_deg, rep.pile.angle_std_deg, rep.pile.valid_flanks);
  if (!pics.skipped.empty() && pictures) std::fprintf(stderr, "lab aor: PNG skipped: %s\n", pics.skipped.c_str());
  std::fprintf(stderr, "lab aor: wrote %s\n", out.final_dir().c_str());
  return 0;
}

int run_lab_shear_job(const std::string& case_path, const std::string& out_dir, int threads, const ShearPictureFn& pictures) {
  cases::LabCase lc;
  cases::load_lab_case(case_path, lc, "shear");
  const std::string source = cases::read_text(case_path);
  lab::ShearSpec& spec = lc.shear;
  if (threads > 0) spec.soil.threads = threads;
  std::fprintf(stderr, "lab shear: layer %s, box %.4g m (%.1f d_max), %zu normal stress(es), %.4g m/s\n", lc.layer.c_str(),
               spec.box_diameter, spec.box_diameter / spec.soil.max_diameter(), spec.normal_stress.size(), spec.shear_speed);
  std::unique_ptr<Progress> prog;
  std::string stage;
  const double dmax = spec.max_displacement > 0 ? spec.max_displacement : 0.1 * spec.box_diameter;
  // The shear stage's progress is its displacement out of dmax; the stages before it (fill,
  // consolidation, bonding) end when the specimen is ready, so their line shows simulated time
  // and steps, with the fraction left at 0. Each line ends with the last values it was given.
  double last_x = 0;
  long long last_steps = 0;
  auto on = [&](const lab::ShearProgress& p) {
    const std::string key = p.stage + std::to_string(p.target);
    if (key != stage) {
      if (prog) prog->finish(last_x, last_steps);
      stage = key;
      char l[120];
      std::snprintf(l, sizeof l, "lab shear %.0f kPa %s", p.target / 1e3, p.stage.c_str());
      prog = std::make_unique<Progress>(l, p.stage == "shear" ? dmax : 1.0);
    }
    last_x = p.stage == "shear" ? p.displacement : 0.0;
    last_steps = p.steps;
    prog->update(last_x, last_steps);
  };
  nlohmann::json sims = nlohmann::json::array();
  const lab::ShearReport rep =
      lab::run_shear(spec, on, [&](const dem::Simulation& s, const lab::ShearRun&) { sims.push_back(simulation_summary(s)); });
  if (prog) prog->finish(last_x, last_steps);
  RunOutput out(out_dir);
  nlohmann::json j, runs = nlohmann::json::array(), strength = nlohmann::json::object();
  for (const auto& r : rep.runs) {
    char name[64];
    std::snprintf(name, sizeof name, "shear_%gkPa.csv", r.target / 1e3);
    std::ostringstream c;
    c << "displacement_m,shear_stress_Pa,normal_stress_Pa,platen_z_m\n";
    for (const auto& q : r.samples) c << q.displacement << ',' << q.tau << ',' << q.sigma << ',' << q.platen_z << '\n';
    write_file_atomic(out.file(name), c.str());
    char key[32];
    std::snprintf(key, sizeof key, "%g", r.target / 1e3);
    strength[key] = r.peak_tau / 1e3;
    runs.push_back({{"normal_stress_kPa", r.target / 1e3},
                    {"shear_strength_kPa", r.peak_tau / 1e3},
                    {"peak_displacement_m", r.peak_displacement},
                    {"normal_stress_mean_kPa", r.sigma_mean / 1e3},
                    {"normal_stress_rms_deviation", r.sigma_rms_dev},
                    {"normal_stress_max_deviation", r.sigma_max_dev},
                    {"inertial_number", r.inertial_number},
                    {"specimen_height_m", r.specimen_height},
                    {"particles", r.particles},
                    {"particles_lost", r.lost},
                    {"bonds_formed", r.bonds_formed},
                    {"bonds_broken", r.bonds_broken},
                    {"steps", {{"total", r.steps}, {"consolidation", r.steps_consolidation}, {"shear", r.steps_shear}}},
                    {"wall_seconds", r.wall_seconds},
                    {"csv", name}});
  }
  j["case"] = lc.path;
  j["test"] = "direct shear, round box of two rings (Hao et al. 2025 Section 2.3.2)";
  j["shear_strength_kPa"] = strength;
  j["runs"] = runs;
  if (rep.has_mohr_coulomb) {
    j["cohesion_kPa"] = rep.mc.cohesion / 1e3;
    j["friction_angle_deg"] = rep.mc.friction_angle_deg;
    j["mohr_coulomb_r2"] = rep.mc.r2;
  } else {
    j["cohesion_kPa"] = nullptr;
    j["friction_angle_deg"] = nullptr;
    j["mohr_coulomb_note"] = "one normal stress: no Mohr-Coulomb line (give normal_stress_kPa a list)";
  }
  const double smin = *std::min_element(spec.normal_stress.begin(), spec.normal_stress.end());
  j["inertial_number"] = {{"value", spec.inertial_number(smin)},
                          {"at_normal_stress_kPa", smin / 1e3},
                          {"bound", spec.max_inertial_number},
                          {"definition", "I = gamma_dot d_mean sqrt(rho / sigma_n), gamma_dot = shear_speed / min(specimen height, 10 d_mean)"},
                          {"band_height_m", spec.band_height()}};
  const double hs = spec.specimen_height > 0 ? spec.specimen_height : 1.8 * spec.ring_height;
  j["sizes"] = {{"box_diameter_m", spec.box_diameter},
                {"ring_height_m", spec.ring_height},
                {"specimen_height_m", hs},
                {"box_in_mean_diameters", rep.box_diameters_mean},
                {"box_in_max_diameters", rep.box_diameters_max},
                {"specimen_height_in_max_diameters", rep.height_diameters_max},
                {"rule", "box diameter >= " + std::to_string(spec.min_diameters) + " d_max, specimen height >= " +
                             std::to_string(spec.min_height_diameters) + " d_max"}};
  j["shear"] = {{"speed_m_s", spec.shear_speed}, {"max_displacement_m", dmax},
                {"shear_stress", "(F_x(upper ring) + F_x(platen)) / (pi D^2 / 4), nominal area"},
                {"shear_strength", "peak shear stress over the displacement"}};
  j["servo"] = {{"gain", spec.servo_gain},
                {"max_speed_m_s", spec.servo_max_speed},
                {"law", "v_z = gain (d_mean / T_Rayleigh) (sigma - target) / target, |v_z| <= max_speed, from the platen force of the last step"}};
  j["soil"] = soil_json(spec.soil, lc.layer);
  j["bonds"] = spec.bonds && spec.soil.layer.soil_soil.bond.enabled;
  j["wall_seconds"] = rep.wall_seconds;
  j["simulation"] = sims.empty() ? nlohmann::json() : sims.back();
  j["simulations"] = sims;
  LabPictureFiles pics;
  if (pictures) pics = pictures(out.file(""), rep, "lab shear (" + lc.layer + ")");
  else pics.skipped = "--no-pictures";
  commit_run(out, j, pics, source);
  for (const auto& r : rep.runs)
    std::fprintf(stderr, "lab shear: %.0f kPa: shear strength %.2f kPa at %.2f mm (sigma %.2f kPa, I = %.2e, %zu particles, %.1f s)\n",
                 r.target / 1e3, r.peak_tau / 1e3, 1e3 * r.peak_displacement, r.sigma_mean / 1e3, r.inertial_number,
                 r.particles, r.wall_seconds);
  if (rep.has_mohr_coulomb)
    std::fprintf(stderr, "lab shear: Mohr-Coulomb c = %.2f kPa, phi = %.2f deg (R^2 %.3f)\n", rep.mc.cohesion / 1e3,
                 rep.mc.friction_angle_deg, rep.mc.r2);
  if (!pics.skipped.empty() && pictures) std::fprintf(stderr, "lab shear: PNG skipped: %s\n", pics.skipped.c_str());
  std::fprintf(stderr, "lab shear: wrote %s\n", out.final_dir().c_str());
  return 0;
}

int run_lab_tension_job(const std::string& case_path, const std::string& out_dir, int threads) {
  cases::LabCase lc;
  cases::load_lab_case(case_path, lc, "tension");
  const std::string source = cases::read_text(case_path);
  lab::TensionSpec& spec = lc.tension;
  if (threads > 0) spec.soil.threads = threads;
  std::fprintf(stderr, "lab tension: layer %s, specimen %.4g m (%.1f d_max) x %.4g m, consolidated at %.4g kPa, pulled at %.4g m/s\n",
               lc.layer.c_str(), spec.box_diameter, spec.box_diameter / spec.soil.max_diameter(), spec.height(),
               spec.consolidation_stress / 1e3, spec.pull_speed);
  std::unique_ptr<Progress> prog;
  std::string stage;
  double last_x = 0;
  long long last_steps = 0;
  auto on = [&](const lab::TensionProgress& p) {
    if (p.stage != stage) {
      if (prog) prog->finish(last_x, last_steps);
      stage = p.stage;
      prog = std::make_unique<Progress>("lab tension " + stage, p.stage == "pull" ? spec.max_strain : 1.0);
    }
    last_x = p.stage == "pull" ? p.strain : 0.0;
    last_steps = p.steps;
    prog->update(last_x, last_steps);
  };
  dem::Simulation sim;
  const lab::TensionRun r = lab::run_tension(spec, sim, on);
  if (prog) prog->finish(last_x, last_steps);
  RunOutput out(out_dir);
  std::ostringstream c;
  c.precision(10);
  c << "separation_m,strain,force_N,force_top_N,force_bottom_N,tensile_stress_Pa,bonds_broken_pull\n";
  for (const auto& q : r.samples)
    c << q.separation << ',' << q.strain << ',' << q.force << ',' << q.force_top << ',' << q.force_bottom << ',' << q.stress
      << ',' << q.bonds_broken << '\n';
  write_file_atomic(out.file("tension.csv"), c.str());
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  nlohmann::json j;
  j["case"] = lc.path;
  j["test"] = "direct tension of a bonded specimen, free laterally, gripped bands pulled apart (lab/tension.hpp)";
  j["tensile_strength_kPa"] = r.peak_stress / 1e3;
  j["peak_force_N"] = r.peak_force;
  j["strain_at_peak"] = r.peak_strain;
  j["separation_at_peak_m"] = r.peak_separation;
  j["start_force_N"] = r.start_force;
  j["stopped_after_peak"] = r.stopped_after_peak;
  j["final_strain"] = r.samples.empty() ? 0.0 : r.samples.back().strain;
  j["closed_form"] = {
      {"bound_kPa", r.bound.bound / 1e3},
      {"bound_plane_height_m", r.bound.bound_height},
      {"ideal_kPa", r.bound.ideal / 1e3},
      {"ideal_plane_height_m", r.bound.ideal_height},
      {"definition",
       "at the start of the pull, least over the planes of the gauge of the sum over the bonds crossing it, / A: bound = "
       "cap |cos theta| + tau_max A_b |sin theta| (an upper bound of sigma_t, JKR adhesion aside); ideal = cap |cos theta| "
       "(every crossing bond at its normal capacity at once); cap = min(sigma_max A_b, tension + S_n A_b (max_distance - "
       "distance)) (lab/tension.hpp)"}};
  j["bonds"] = {{"formed", r.bonds_formed},
                {"broken", r.bonds_broken},
                {"broken_before_release", r.bonds_broken - r.bonds_broken_release - r.bonds_broken_pull},
                {"broken_release", r.bonds_broken_release},
                {"broken_pull", r.bonds_broken_pull},
                {"broken_pull_by_separation", r.bonds_separated_pull},
                {"enabled", spec.bonds && spec.soil.layer.soil_soil.bond.enabled}};
  j["failure_plane"] = {{"height_m", num(r.failure_height)},
                        {"height_fraction", num(r.failure_height_fraction)},
                        {"bonds_broken_in_slice", r.bonds_crossing_failure},
                        {"slice_m", r.slice},
                        {"broken_by_slice", r.broken_by_slice},
                        {"definition", "slice (from the specimen's bottom, heights at the start of the pull) where most bonds broke during the pull"}};
  j["specimen"] = {{"diameter_m", spec.box_diameter},
                   {"height_m", r.specimen_height},
                   {"bottom_m", r.bottom},
                   {"top_m", r.top},
                   {"area_m2", r.area},
                   {"gauge_length_m", r.gauge_length},
                   {"grip_thickness_m", spec.grip()},
                   {"grip_particles", {{"bottom", r.grip_bottom}, {"top", r.grip_top}}},
                   {"diameter_in_max_diameters", spec.box_diameter / spec.soil.max_diameter()},
                   {"consolidation_stress_kPa", spec.consolidation_stress / 1e3},
                   {"lateral", "free: the platen, the rings and the bottom plate are removed after the bonds formed"}};
  j["pull"] = {{"speed_m_s", spec.pull_speed},
               {"ramp_time_s", spec.ramp_time},
               {"max_strain", spec.max_strain},
               {"stop_fraction", spec.stop_fraction},
               {"release_time_s", spec.release_time},
               {"release", "platen and rings removed, the specimen settles on the plate; then the plate is removed and the bands gripped"},
               {"force", "(T_top + T_bottom) / 2, T = the specimen's pull on each grip (contacts and bonds, the gripped particles' weight excluded)"},
               {"stress", "force / (pi D^2 / 4), nominal area"},
               {"strain", "separation increase / gauge length"}};
  j["inertial_number"] = {{"value", r.inertial_number},
                          {"bound", spec.max_inertial_number},
                          {"definition", "I = (pull_speed / gauge length) d_mean sqrt(rho / consolidation_stress)"}};
  j["servo"] = {{"gain", spec.servo_gain}, {"max_speed_m_s", spec.servo_max_speed}};
  j["soil"] = soil_json(spec.soil, lc.layer);
  j["particles"] = r.particles;
  j["particles_lost"] = r.lost;
  j["steps"] = {{"total", r.steps}, {"consolidation", r.steps_consolidation}, {"release", r.steps_release}, {"pull", r.steps_pull}};
  j["wall_seconds"] = r.wall_seconds;
  j["simulation"] = simulation_summary(sim);
  LabPictureFiles pics;
  pics.skipped = "the tension test draws no pictures (tension.csv has the curve)";
  commit_run(out, j, pics, source);
  std::fprintf(stderr,
               "lab tension: tensile strength %.3f kPa (peak %.2f N) at strain %.4g; bonds %zu formed, %zu broken in the pull; "
               "failure plane at %.1f mm (%.0f %% of the height); %zu particles (%zu lost), %.1f s\n",
               r.peak_stress / 1e3, r.peak_force, r.peak_strain, r.bonds_formed, r.bonds_broken_pull, 1e3 * r.failure_height,
               100 * r.failure_height_fraction, r.particles, r.lost, r.wall_seconds);
  std::fprintf(stderr, "lab tension: wrote %s\n", out.final_dir().c_str());
  return 0;
}

}  // namespace trench::jobs
