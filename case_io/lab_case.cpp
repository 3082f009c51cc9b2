#include "case_io/lab_case.hpp"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "case_io/interaction_reader.hpp"

namespace trench::cases {

namespace {

void read_soil_overrides(TableReader& r, dem::SoilLayerSpec& L) {
  dem::Material& m = L.soil;
  m.density = r.positive("density", m.density);
  m.poisson = r.number("poisson", m.poisson);
  if (!(m.poisson > -1 && m.poisson < 0.5)) r.fail("poisson", "a Poisson's ratio in (-1, 0.5)");
  const bool g = r.has("shear_modulus"), e = r.has("youngs_modulus");
  if (g || e) {
    m.shear_modulus = g ? r.positive("shear_modulus") : 0.0;
    m.youngs_modulus = e ? r.positive("youngs_modulus") : 0.0;
    try {
      dem::Material c = m;
      c.complete();
    } catch (const std::exception& ex) {
      r.fail(g ? "shear_modulus" : "youngs_modulus", std::string("consistent elastic constants: ") + ex.what());
    }
  }
  read_interaction(r, L.soil_soil, {InteractionReading::Mode::Overrides, "", true}, "'" + m.name + "'-'" + m.name + "'");
  read_interaction(r, L.soil_steel, {InteractionReading::Mode::Overrides, "steel_", false}, "'" + m.name + "'-'steel'");
}

void read_lab_soil(TableReader& r, lab::LabSoil& s, std::string& layer) {
  layer = r.string("layer", "surface");
  if (layer != "surface" && layer != "middle" && layer != "deep")
    r.fail("layer", "a layer of the soil bin: \"surface\", \"middle\" or \"deep\"");
  s.layer = dem::SoilBinSpec::paper_layer(layer);
  s.diameter_mean = r.positive("particle_diameter_mean", s.diameter_mean);
  s.diameter_std = r.non_negative("particle_diameter_std", s.diameter_std);
  s.truncation = r.non_negative("truncation", s.truncation);
  if (!(s.diameter_mean - s.truncation * s.diameter_std > 0))
    r.fail("particle_diameter_std", "mean - truncation x std > 0 (positive smallest diameter)");
  s.coarse_grain_diameter = r.non_negative("coarse_grain_diameter", s.coarse_grain_diameter);
  const long long seed = r.integer("seed", static_cast<long long>(s.seed));
  if (seed < 0) r.fail("seed", "an integer >= 0");
  s.seed = static_cast<std::uint64_t>(seed);
  const long long th = r.integer("threads", s.threads);
  if (th < 1 || th > 256) r.fail("threads", "an integer in [1, 256]");
  s.threads = static_cast<int>(th);
  s.dt = r.non_negative("dt", s.dt);
  s.rayleigh_fraction = r.positive("rayleigh_fraction", s.rayleigh_fraction);
  if (s.rayleigh_fraction > 1) r.fail("rayleigh_fraction", "a fraction in (0, 1]");
  s.max_impact_velocity = r.positive("max_impact_velocity", s.max_impact_velocity);
  s.lattice_gap = r.non_negative("lattice_gap", s.lattice_gap);
  if (s.lattice_gap >= 1) r.fail("lattice_gap", "a fraction in [0, 1)");
  s.packing_estimate = r.positive("packing_estimate", s.packing_estimate);
  if (!(s.packing_estimate > 0.05 && s.packing_estimate < 0.74)) r.fail("packing_estimate", "a solid fraction in (0.05, 0.74)");
  s.gravity = r.vec3("gravity", s.gravity);
  s.settle_surface_energy_factor = r.non_negative("settle_surface_energy_factor", s.settle_surface_energy_factor);
  s.settle_speed = r.positive("settle_speed", s.settle_speed);
  s.settle_ke_per_particle = r.non_negative("settle_ke_per_particle", s.settle_ke_per_particle);
  const long long ms = r.integer("max_stage_steps", s.max_stage_steps);
  if (ms < 1) r.fail("max_stage_steps", "an integer >= 1");
  s.max_stage_steps = ms;
  const long long ce = r.integer("check_every", s.check_every);
  if (ce < 1 || ce > 1000000) r.fail("check_every", "an integer in [1, 1000000]");
  s.check_every = static_cast<int>(ce);
  if (const toml::table* st = r.subtable("soil")) {
    TableReader sr(*st, r.file(), r.where() + ".soil");
    read_soil_overrides(sr, s.layer);
    sr.finish();
  }
}

// Runs a validation; a LabError / invalid_argument becomes a CaseError at the key its message
// names ("lab ...: KEY ..."), or at the table when the key is not in it.
template <class F>
void checked(TableReader& r, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    std::string msg = e.what();
    std::string key;
    const auto colon = msg.find(": ");
    if (colon != std::string::npos) {
      const std::size_t b = colon + 2;
      std::size_t end = b;
      while (end < msg.size() && (std::isalnum(static_cast<unsigned char>(msg[end])) || msg[end] == '_')) ++end;
      key = msg.substr(b, end - b);
    }
    if (key == "normal_stress") key = "normal_stress_kPa";
    if (key == "consolidation_stress") key = "consolidation_stress_kPa";
    if (!key.empty() && r.has(key))
      throw CaseError(r.location(key) + ": [" + r.where() + "] key '" + key + "': " + msg);
    throw CaseError(r.location(key) + ": [" + r.where() + "] " + msg + (key.empty() ? "" : " (key '" + key + "' not in the table: its default)"));
  }
}

// The box specimen's servo, consolidation and relaxation keys, shared by [lab.shear] and
// [lab.tension] (lab/specimen.hpp).
template <class TestSpec>
void read_servo(TableReader& a, TestSpec& s) {
  s.servo_gain = a.positive("servo_gain", s.servo_gain);
  s.servo_max_speed = a.positive("servo_max_speed", s.servo_max_speed);
  s.consolidation_time = a.non_negative("consolidation_time", s.consolidation_time);
  s.consolidation_tolerance = a.positive("consolidation_tolerance", s.consolidation_tolerance);
  if (s.consolidation_tolerance >= 1) a.fail("consolidation_tolerance", "a fraction in (0, 1)");
  s.relax_time = a.non_negative("relax_time", s.relax_time);
}

}  // namespace

void load_lab_case(const std::string& path, LabCase& out, const std::string& need) {
  out.path = path;
  toml::table root = parse_file(path);
  TableReader top(root, path, "top level");
  const toml::table* t = top.subtable("lab");
  if (!t) throw CaseError(path + ": missing [lab] table");
  top.finish();
  TableReader r(*t, path, "lab");
  read_lab_soil(r, out.soil, out.layer);
  checked(r, [&] { out.soil.validate(); });
  if (const toml::table* at = r.subtable("aor")) {
    TableReader a(*at, path, "lab.aor");
    lab::AorSpec& s = out.aor;
    s.soil = out.soil;
    s.cylinder_diameter = a.positive("cylinder_diameter", s.cylinder_diameter);
    s.cylinder_height = a.non_negative("cylinder_height", s.cylinder_height);
    s.fill_height = a.positive("fill_height", s.fill_height);
    if (s.cylinder_height > 0 && s.cylinder_height < s.fill_height) a.fail("cylinder_height", "0 (auto) or >= fill_height");
    s.lift_speed = a.positive("lift_speed", s.lift_speed);
    s.min_diameters = a.positive("min_diameters", s.min_diameters);
    s.resettle_time = a.non_negative("resettle_time", s.resettle_time);
    s.rest_time = a.non_negative("rest_time", s.rest_time);
    const long long planes = a.integer("planes", s.pile.planes);
    if (planes < 8 || planes > 360) a.fail("planes", "an integer in [8, 360] (at least 8 vertical planes)");
    s.pile.planes = static_cast<int>(planes);
    s.pile.slab = a.non_negative("slab", s.pile.slab);
    s.pile.bin = a.non_negative("bin", s.pile.bin);
    const long long gap = a.integer("max_gap", s.pile.max_gap);
    if (gap < 0 || gap > 100) a.fail("max_gap", "an integer in [0, 100]");
    s.pile.max_gap = static_cast<int>(gap);
    s.pile.fit_lo = a.non_negative("fit_lo", s.pile.fit_lo);
    s.pile.fit_hi = a.positive("fit_hi", s.pile.fit_hi);
    if (!(s.pile.fit_hi <= 1)) a.fail("fit_hi", "a fraction of the radial extent in (fit_lo, 1]");
    if (!(s.pile.fit_lo < s.pile.fit_hi)) a.fail("fit_lo", "a fraction below fit_hi");
    const long long mp = a.integer("min_points", s.pile.min_points);
    if (mp < 2 || mp > 1000) a.fail("min_points", "an integer in [2, 1000]");
    s.pile.min_points = static_cast<int>(mp);
    a.finish();
    checked(a, [&] { s.validate(); });
    out.has_aor = true;
  }
  if (const toml::table* st = r.subtable("shear")) {
    TableReader a(*st, path, "lab.shear");
    lab::ShearSpec& s = out.shear;
    s.soil = out.soil;
    s.box_diameter = a.positive("box_diameter", s.box_diameter);
    s.ring_height = a.positive("ring_height", s.ring_height);
    s.specimen_height = a.non_negative("specimen_height", s.specimen_height);
    std::vector<double> kpa;
    for (double v : s.normal_stress) kpa.push_back(v / 1e3);
    kpa = a.numbers("normal_stress_kPa", kpa);
    if (kpa.empty()) a.fail("normal_stress_kPa", "one or more normal stresses in kPa");
    s.normal_stress.clear();
    for (double v : kpa) {
      if (!(v > 0 && std::isfinite(v))) a.fail("normal_stress_kPa", "normal stresses > 0 kPa");
      s.normal_stress.push_back(v * 1e3);
    }
    s.shear_speed = a.positive("shear_speed", s.shear_speed);
    s.max_displacement = a.non_negative("max_displacement", s.max_displacement);
    s.max_inertial_number = a.positive("max_inertial_number", s.max_inertial_number);
    read_servo(a, s);
    s.bonds = a.boolean("bonds", s.bonds);
    const long long re = a.integer("record_every", s.record_every);
    if (re < 0 || re > 100000000) a.fail("record_every", "an integer >= 0 (0 = every 0.1 mm)");
    s.record_every = static_cast<int>(re);
    s.min_diameters = a.positive("min_diameters", s.min_diameters);
    s.min_height_diameters = a.positive("min_height_diameters", s.min_height_diameters);
    a.finish();
    checked(a, [&] { s.validate(); });
    out.has_shear = true;
  }
  if (const toml::table* tt = r.subtable("tension")) {
    TableReader a(*tt, path, "lab.tension");
    lab::TensionSpec& s = out.tension;
    s.soil = out.soil;
    s.box_diameter = a.positive("box_diameter", s.box_diameter);
    s.ring_height = a.positive("ring_height", s.ring_height);
    s.specimen_height = a.non_negative("specimen_height", s.specimen_height);
    s.consolidation_stress = 1e3 * a.positive("consolidation_stress_kPa", s.consolidation_stress / 1e3);
    s.grip_thickness = a.non_negative("grip_thickness", s.grip_thickness);
    s.pull_speed = a.positive("pull_speed", s.pull_speed);
    s.ramp_time = a.non_negative("ramp_time", s.ramp_time);
    s.max_strain = a.positive("max_strain", s.max_strain);
    if (s.max_strain > 1) a.fail("max_strain", "a strain in (0, 1]");
    s.stop_fraction = a.non_negative("stop_fraction", s.stop_fraction);
    if (s.stop_fraction >= 1) a.fail("stop_fraction", "a fraction of the peak in [0, 1) (0 = pull to max_strain)");
    s.max_inertial_number = a.positive("max_inertial_number", s.max_inertial_number);
    read_servo(a, s);
    s.release_time = a.non_negative("release_time", s.release_time);
    s.bonds = a.boolean("bonds", s.bonds);
    const long long re = a.integer("record_every", s.record_every);
    if (re < 0 || re > 100000000) a.fail("record_every", "an integer >= 0 (0 = 500 rows up to max_strain)");
    s.record_every = static_cast<int>(re);
    s.min_diameters = a.positive("min_diameters", s.min_diameters);
    s.min_height_diameters = a.positive("min_height_diameters", s.min_height_diameters);
    s.min_gauge_diameters = a.positive("min_gauge_diameters", s.min_gauge_diameters);
    a.finish();
    checked(a, [&] { s.validate(); });
    out.has_tension = true;
  }
  r.finish();
  if (need == "aor" && !out.has_aor) throw CaseError(r.location("aor") + ": [lab] the case has no [lab.aor] table");
  if (need == "tension" && !out.has_tension)
    throw CaseError(r.location("tension") + ": [lab] the case has no [lab.tension] table");
  if (need == "shear" && !out.has_shear) throw CaseError(r.location("shear") + ": [lab] the case has no [lab.shear] table");
}

void check_lab_case_text(const std::string& text, const std::string& need, const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / ("trench-" + tag + "-" + std::to_string(::getpid()) + "-" + need + ".toml");
  {
    std::ofstream f(tmp);
    f << text;
  }
  std::error_code ec;
  try {
    LabCase lc;
    load_lab_case(tmp.string(), lc, need);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::remove(tmp, ec);
}

}  // namespace trench::cases
