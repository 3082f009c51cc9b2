#include "case_io/soil_bin_case.hpp"

#include <cmath>

#include "case_io/interaction_reader.hpp"
#include "runs/interaction_json.hpp"

namespace trench::cases {

namespace {

void read_material(TableReader& r, dem::Material& m) {
  m.density = r.positive("density", m.density);
  m.poisson = r.number("poisson", m.poisson);
  if (!(m.poisson > -1 && m.poisson < 0.5)) r.fail("poisson", "a Poisson's ratio in (-1, 0.5)");
  const bool g = r.has("shear_modulus"), e = r.has("youngs_modulus");
  if (g || e) {
    m.shear_modulus = g ? r.positive("shear_modulus") : 0.0;
    m.youngs_modulus = e ? r.positive("youngs_modulus") : 0.0;
  } else {
    r.number("shear_modulus", 0.0);
    r.number("youngs_modulus", 0.0);
  }
  try {
    dem::Material c = m;
    c.complete();
  } catch (const std::exception& ex) {
    r.fail(g ? "shear_modulus" : "youngs_modulus", std::string("consistent elastic constants: ") + ex.what());
  }
}

}  // namespace

void read_soil_bin(TableReader& r, dem::SoilBinSpec& s) {
  s.length = r.positive("length", s.length);
  s.width = r.positive("width", s.width);
  s.depth = r.positive("depth", s.depth);
  s.diameter_mean = r.positive("particle_diameter_mean", s.diameter_mean);
  s.diameter_std = r.non_negative("particle_diameter_std", s.diameter_std);
  s.truncation = r.non_negative("truncation", s.truncation);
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
  s.gravity = r.vec3("gravity", s.gravity);
  s.skin = r.non_negative("skin", s.skin);
  s.max_impact_velocity = r.positive("max_impact_velocity", s.max_impact_velocity);
  s.lattice_gap = r.non_negative("lattice_gap", s.lattice_gap);
  if (s.lattice_gap >= 1) r.fail("lattice_gap", "a fraction in [0, 1)");
  s.packing_estimate = r.positive("packing_estimate", s.packing_estimate);
  if (!(s.packing_estimate > 0.05 && s.packing_estimate < 0.74)) r.fail("packing_estimate", "a solid fraction in (0.05, 0.74)");
  s.overfill_height = r.non_negative("overfill_height", s.overfill_height);
  s.settle_ke_per_particle = r.non_negative("settle_ke_per_particle", s.settle_ke_per_particle);
  s.settle_speed = r.positive("settle_speed", s.settle_speed);
  const long long ms = r.integer("settle_max_steps", s.settle_max_steps);
  if (ms < 1) r.fail("settle_max_steps", "an integer >= 1");
  s.settle_max_steps = ms;
  const long long ce = r.integer("check_every", s.check_every);
  if (ce < 1 || ce > 1000000) r.fail("check_every", "an integer in [1, 1000000]");
  s.check_every = static_cast<int>(ce);
  s.resettle_time = r.non_negative("resettle_time", s.resettle_time);
  s.relax_time = r.non_negative("relax_time", s.relax_time);
  s.form_bonds = r.boolean("form_bonds", s.form_bonds);
  {
    const std::string sides = r.string("sides", s.periodic_sides ? "periodic" : "walls");
    if (sides != "walls" && sides != "periodic") r.fail("sides", "\"walls\" or \"periodic\"");
    s.periodic_sides = sides == "periodic";
  }
  s.settle_surface_energy_factor = r.non_negative("settle_surface_energy_factor", s.settle_surface_energy_factor);
  s.settle_friction_factor = r.non_negative("settle_friction_factor", s.settle_friction_factor);
  s.settle_rolling_friction_factor = r.non_negative("settle_rolling_friction_factor", s.settle_rolling_friction_factor);
  s.settle_gravity_factor = r.positive("settle_gravity_factor", s.settle_gravity_factor);
  if (s.settle_gravity_factor < 1 || s.settle_gravity_factor > 20) r.fail("settle_gravity_factor", "a factor in [1, 20]");

  if (const toml::table* st = r.subtable("steel")) {
    TableReader sr(*st, r.file(), r.where() + ".steel");
    s.steel.name = sr.string("name", s.steel.name);
    if (s.steel.name.empty()) sr.fail("name", "a non-empty material name");
    read_material(sr, s.steel);
    sr.finish();
  }

  if (const toml::array* la = r.array_of_tables("layers")) {
    if (la->empty()) r.fail("layers", "at least one [[soil_bin.layers]] table");
    s.layers.clear();
    int k = 0;
    for (const auto& node : *la) {
      TableReader lr(*node.as_table(), r.file(), r.where() + ".layers." + std::to_string(k));
      const std::string name = lr.string("name");
      if (name.empty()) lr.fail("name", "a non-empty layer name");
      for (const auto& L : s.layers)
        if (L.name == name) lr.fail("name", "a layer name not used before");
      const bool paper = name == "surface" || name == "middle" || name == "deep";
      const std::string base = lr.string("based_on", paper ? name : "");
      if (base != "surface" && base != "middle" && base != "deep")
        lr.fail("based_on", "the paper layer to start from: \"surface\", \"middle\" or \"deep\"");
      dem::SoilLayerSpec L = dem::SoilBinSpec::paper_layer(base);
      L.name = name;
      if (!paper || base != name) L.soil.name = "soil_" + name;
      L.top = lr.non_negative("top", L.top);
      L.bottom = lr.positive("bottom", L.bottom);
      if (!(L.bottom > L.top)) lr.fail("bottom", "a depth below top (" + std::to_string(L.top) + " m)");
      const double expect = s.layers.empty() ? 0.0 : s.layers.back().bottom;
      if (std::abs(L.top - expect) > 1e-12)
        lr.fail("top", "layers listed top-down and contiguous: top = " + std::to_string(expect) + " m");
      L.soil.name = lr.string("material", L.soil.name);
      if (L.soil.name.empty()) lr.fail("material", "a non-empty material name");
      if (L.soil.name == s.steel.name) lr.fail("material", "a name other than the wall material '" + s.steel.name + "'");
      for (const auto& P : s.layers)
        if (P.soil.name == L.soil.name) lr.fail("material", "a material name of its own (used by layer '" + P.name + "')");
      L.moisture = lr.non_negative("moisture", L.moisture);
      read_material(lr, L.soil);
      read_interaction(lr, L.soil_soil, {InteractionReading::Mode::Overrides, "", true},
                       "'" + L.soil.name + "'-'" + L.soil.name + "'");
      read_interaction(lr, L.soil_steel, {InteractionReading::Mode::Overrides, "steel_", false},
                       "'" + L.soil.name + "'-'" + s.steel.name + "'");
      lr.finish();
      s.layers.push_back(L);
      ++k;
    }
    if (std::abs(s.layers.back().bottom - s.depth) > 1e-12) {
      TableReader last(*la->back().as_table(), r.file(), r.where() + ".layers." + std::to_string(k - 1));
      last.fail("bottom", "the bin depth " + std::to_string(s.depth) + " m (the deepest layer ends at the bottom)");
    }
  } else if (std::abs(s.layers.back().bottom - s.depth) > 1e-12) {
    r.fail("depth", "0.21 m with the paper's default layers, or [[soil_bin.layers]] that end at this depth");
  }

  s.cross.clear();
  if (const toml::array* ca = r.array_of_tables("cross_layers")) {
    int k = 0;
    for (const auto& node : *ca) {
      TableReader cr(*node.as_table(), r.file(), r.where() + ".cross_layers." + std::to_string(k++));
      const std::string a = cr.string("a"), b = cr.string("b");
      const int ia = s.layer_index(a), ib = s.layer_index(b);
      if (ia < 0) cr.fail("a", "the name of a layer");
      if (ib < 0) cr.fail("b", "the name of a layer");
      if (ia == ib) cr.fail("b", "a layer other than a");
      for (const auto& c : s.cross)
        if ((c.a == a && c.b == b) || (c.a == b && c.b == a)) cr.fail("a", "one entry per pair of layers");
      dem::CrossLayerSpec c;
      c.a = a;
      c.b = b;
      c.params = dem::mix_interactions(s.layers[ia].soil_soil, s.layers[ib].soil_soil);
      read_interaction(cr, c.params, {InteractionReading::Mode::Overrides, "", true},
                       "'" + s.layers[ia].soil.name + "'-'" + s.layers[ib].soil.name + "'");
      cr.finish();
      s.cross.push_back(c);
    }
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw CaseError(r.location("length") + ": [" + r.where() + "] " + e.what());
  }
}

void load_soil_bin_case(const std::string& path, SoilBinCase& out) {
  out.path = path;
  toml::table root = parse_file(path);
  TableReader top(root, path, "top level");
  const toml::table* t = top.subtable("soil_bin");
  if (!t) throw CaseError(path + ": missing [soil_bin] table");
  TableReader r(*t, path, "soil_bin");
  read_soil_bin(r, out.spec);
  r.finish();
  top.finish();
}

}  // namespace trench::cases

namespace trench::cases {

namespace {
// The interaction keys the soil bin's report has always written (runs/interaction_json.hpp: any
// other only where it differs from its default).
constexpr const char* kReportKeys[] = {"restitution",          "static_friction",           "rolling_friction",
                                       "rolling_model",        "surface_energy",            "damping_model",
                                       "bond_normal_stiffness", "bond_shear_stiffness",     "bond_normal_strength",
                                       "bond_shear_strength",  "bond_disk_scale",           "bond_contact_radius_factor",
                                       "bond_stiffness_spread", "bond_strength_spread"};

nlohmann::json interaction_json(const dem::InteractionParams& p) { return trench::interaction_json(p, {kReportKeys, true}); }
}  // namespace

nlohmann::json soil_bin_report_json(const dem::SoilBinSpec& s, const dem::SoilBinReport& r) {
  nlohmann::json j;
  j["bin"] = {{"length_m", s.length}, {"width_m", s.width}, {"depth_m", s.depth},
              {"sides", s.periodic_sides ? "periodic (y wraps over the width)" : "walls"},
              {"frame", "x along travel in [0, length], y across in [-width/2, width/2], z up in [-depth, 0], z = 0 the levelled surface"}};
  j["particles"] = r.particles;
  j["generated"] = r.generated;
  j["trimmed"] = r.trimmed;
  j["diameter"] = {{"mean_m", r.diameter_mean}, {"std_m", r.diameter_std}, {"min_m", r.diameter_min},
                   {"max_m", r.diameter_max}, {"coarse_grained", r.coarse_grained},
                   {"distribution", "normal truncated at mean +- " + std::to_string(s.truncation) + " std"}};
  j["time_step"] = {{"dt_s", r.dt}, {"rayleigh_s", r.rayleigh}, {"stable_s", r.stable}, {"limiting", r.limiting}, {"dt_set_by", r.dt_set_by},
                    {"dt_over_rayleigh", r.rayleigh > 0 ? r.dt / r.rayleigh : 0.0}};
  j["settling"] = {{"threshold_ke_per_particle_J", r.settle_threshold},
                   {"final_ke_per_particle_J", r.ke_per_particle},
                   {"simulated_time_s", r.settle_time},
                   {"steps", r.settle_steps},
                   {"surface_before_trim_mean_m", r.surface_mean_before_trim},
                   {"surface_before_trim_min_m", r.surface_min_before_trim}};
  nlohmann::json st = nlohmann::json::array();
  for (const auto& g : r.stages)
    st.push_back({{"name", g.name}, {"steps", g.steps}, {"simulated_time_s", g.time}, {"added", g.added},
                  {"particles", g.particles}, {"ke_per_particle_J", g.ke_per_particle},
                  {"wall_seconds", g.wall_seconds}});
  j["settling"]["stages"] = st;
  j["settling"]["bond_formation_wall_seconds"] = r.bond_formation_wall_seconds;
  j["settling"]["procedure"] = {
      {"surface_energy_factor", s.settle_surface_energy_factor},
      {"friction_factor", s.settle_friction_factor},
      {"rolling_friction_factor", s.settle_rolling_friction_factor},
      {"gravity_factor", s.settle_gravity_factor},
      {"description",
       "the layers rain down and settle with surface energy, static and rolling friction (soil-soil and soil-steel) "
       "scaled by these factors and gravity x gravity_factor; after the trim at z = 0 the layers' full parameters and "
       "1 g are switched on, the bed re-settles, bonds form and the bonded bed relaxes"}};
  j["contacts"] = r.contacts;
  j["mean_coordination"] = r.mean_coordination;
  j["bonds"] = {{"enabled", r.bonds_enabled},       {"formed", r.bonds_formed},
                {"broken_during_relax", r.bonds_broken}, {"active", r.bonds_active},
                {"per_particle", r.bonds_per_particle},  {"max_formation_distance_over_sum_of_radii", r.max_bond_gap_ratio}};
  j["layer_mismatches"] = {{"count", r.layer_mismatches}, {"max_excursion_m", r.max_layer_mismatch}};
  nlohmann::json layers = nlohmann::json::array();
  for (std::size_t k = 0; k < r.layers.size(); ++k) {
    const auto& L = r.layers[k];
    const auto& S = s.layers[k];
    layers.push_back({{"name", L.name},
                      {"material", L.material},
                      {"top_depth_m", L.top},
                      {"bottom_depth_m", L.bottom},
                      {"moisture_percent", L.moisture},
                      {"particles", L.particles},
                      {"mass_kg", L.mass},
                      {"bulk_density_kg_m3", L.bulk_density},
                      {"solid_fraction", L.solid_fraction},
                      {"solid_fraction_interior", L.solid_fraction_interior},
                      {"solid_fraction_before_cohesion", L.solid_fraction_settled},
                      {"mean_coordination", L.mean_coordination},
                      {"bonds_broken", L.bonds_broken},
                      {"particle_density_kg_m3", S.soil.density},
                      {"shear_modulus_Pa", S.soil.shear_modulus},
                      {"poisson", S.soil.poisson},
                      {"soil_soil", interaction_json(S.soil_soil)},
                      {"soil_steel", interaction_json(S.soil_steel)}});
  }
  j["layers"] = layers;
  nlohmann::json cross = nlohmann::json::array();
  for (std::size_t a = 0; a < s.layers.size(); ++a)
    for (std::size_t b = a + 1; b < s.layers.size(); ++b) {
      dem::InteractionParams p = dem::mix_interactions(s.layers[a].soil_soil, s.layers[b].soil_soil);
      std::string how = "mixed";
      for (const auto& c : s.cross)
        if ((c.a == s.layers[a].name && c.b == s.layers[b].name) || (c.b == s.layers[a].name && c.a == s.layers[b].name)) {
          p = c.params;
          how = "case";
        }
      cross.push_back({{"a", s.layers[a].name}, {"b", s.layers[b].name}, {"source", how}, {"params", interaction_json(p)}});
    }
  j["cross_layers"] = cross;
  j["steel"] = {{"density_kg_m3", s.steel.density}, {"shear_modulus_Pa", s.steel.shear_modulus}, {"poisson", s.steel.poisson}};
  j["choices"] = {
      {"soil_elastic", "not given by the paper: G = 1e7 Pa, nu = 0.3 for every layer unless the case says otherwise; "
                       "the Rayleigh step scales as 1/sqrt(G) (the paper's 3e-6 s at 15 % Rayleigh implies G ~ 5e7-1e8 Pa)"},
      {"mixing_rule", "cross-layer pairs: arithmetic mean of restitution, friction, rolling friction, disk scale, contact-radius "
                      "factor and spreads; geometric mean of surface energy and bond stiffnesses; the weaker bond strengths"},
      {"non_significant", "Table 1 centre: restitution soil-soil 0.5, static friction soil-soil 0.6, restitution soil-steel "
                          "0.35, rolling friction soil-steel 0.3"},
      {"soil_steel_surface_energy", "0 (the paper gives none)"},
      {"trim", "particles whose centres lie above z = 0 are removed; layers and densities count centres"},
      {"bulk_density_note",
       "1810 kg/m^3 is the particle density (paper Section 2.1); bulk density = solid fraction x 1810. The paper's "
       "measured field densities (1.83, 1.74, 1.86 g/cm^3) are bulk densities of moist soil, which a bed of 1810 "
       "kg/m^3 spheres (solid fraction < 0.64) cannot reach. solid_fraction counts centres over the whole layer "
       "(wall bands included); solid_fraction_interior only one largest diameter away from the walls and bottom"}};
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

}  // namespace trench::cases
