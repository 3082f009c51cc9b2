#pragma once
// Lab-test cases (`trench-simulation lab aor|shear|tension --case FILE.toml`): strict TOML (DESIGN.md §6).
//
//   [lab]                      # the soil: one layer of the soil bin, its sizes and settling
//   layer = "surface"          # "surface", "middle" or "deep" (dem::SoilBinSpec::paper_layer)
//   particle_diameter_mean = 2.5e-3  particle_diameter_std = 0.25e-3  truncation = 2.0   # m
//   coarse_grain_diameter = 0  # m, > 0: coarse grained (std scaled like the soil bin)
//   seed = 1  threads = 1  dt = 0 (auto)  rayleigh_fraction = 0.15  max_impact_velocity = 2.0
//   lattice_gap = 0.05  packing_estimate = 0.55  gravity = [0, 0, -9.81]
//   settle_surface_energy_factor = 0  settle_speed = 5e-3  settle_ke_per_particle = 0 (J, auto)
//   max_stage_steps = 400000  check_every = 50
//   [lab.soil]                 # optional overrides of the layer's parameters
//   density  shear_modulus | youngs_modulus  poisson
//   restitution  static_friction  rolling_friction  rolling_model  rolling_damping  surface_energy
//   damping_model ("exact" | "edem")  bond  bond_normal_stiffness  bond_shear_stiffness
//   bond_normal_strength  bond_shear_strength  bond_disk_scale  bond_contact_radius_factor
//   bond_break_on_separation
//   bond_stiffness_spread  bond_strength_spread
//   steel_restitution  steel_static_friction  steel_rolling_friction  steel_rolling_model
//   steel_rolling_damping  steel_surface_energy  steel_damping_model      (soil-steel pair)
//   normal_model ("hertz" or a plug-in normal term, with its own keys)  (and steel_ forms)
//   (every key, range and default: the terms' declarations, dem/terms/registry.hpp)
//   [lab.aor]                  # lab::AorSpec
//   cylinder_diameter  cylinder_height (0 = 1.25 fill)  fill_height  lift_speed  min_diameters
//   resettle_time  rest_time  planes (>= 8)  slab  bin  max_gap  fit_lo  fit_hi  min_points
//   [lab.shear]                # lab::ShearSpec
//   box_diameter  ring_height  specimen_height (0 = 1.8 ring_height)
//   normal_stress_kPa = [100]  shear_speed  max_displacement (0 = 0.1 D)  max_inertial_number
//   servo_gain  servo_max_speed  consolidation_time  consolidation_tolerance  relax_time  bonds
//   record_every  min_diameters  min_height_diameters
//   [lab.tension]              # lab::TensionSpec (lab/tension.hpp)
//   box_diameter  ring_height  specimen_height (0 = 1.8 ring_height)      (m: the mould)
//   consolidation_stress_kPa = 10  grip_thickness (m, 0 = 2 d_mean)  pull_speed (m/s)
//   ramp_time (s)  max_strain  stop_fraction  max_inertial_number  servo_gain  servo_max_speed
//   consolidation_time  consolidation_tolerance  relax_time  release_time (s)  bonds
//   record_every  min_diameters  min_height_diameters  min_gauge_diameters
//
// Every error (syntax, unknown key, bad value, a box smaller than 10 particle diameters, a shear
// speed above the inertial-number bound, a pull too fast) is a CaseError naming the file, line and key.
#include <string>

#include "case_io/case_reader.hpp"
#include "lab/aor.hpp"
#include "lab/shear.hpp"
#include "lab/tension.hpp"

namespace trench::cases {

struct LabCase {
  std::string path, layer;
  lab::LabSoil soil;
  bool has_aor = false, has_shear = false, has_tension = false;
  lab::AorSpec aor;       // soil copied in
  lab::ShearSpec shear;   // soil copied in
  lab::TensionSpec tension;   // soil copied in
};

// Reads the file; `need` = "aor", "shear", "tension" or "" (any): a missing [lab.<need>] is an error.
void load_lab_case(const std::string& path, LabCase& out, const std::string& need = "");

// Reads a lab case given as text (one a pipeline derived) exactly as its run will: through a
// temporary file named after `tag`, removed afterwards. Throws what load_lab_case throws.
void check_lab_case_text(const std::string& text, const std::string& need, const std::string& tag);

}  // namespace trench::cases
