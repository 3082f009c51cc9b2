// The soil bin's written forms (split from soil_bin.cpp, issue #22): the spec's physics summary
// (the key lines a saved bin is checked against) and the soil-bin state file, save and load.
#include <algorithm>
#include <cstring>
#include <map>
#include <sstream>
#include <string>

#include "common/text.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "dem/soil_bin.hpp"
#include "dem/terms/registry.hpp"

namespace dem {

namespace text = trench::text;

namespace {

constexpr char kExtraMagic[8] = {'S', 'O', 'I', 'L', 'B', 'I', 'N', '1'};

// The keys the summary has always written, in their order (a saved bin's summary is compared line
// by line: keeping them keeps older states valid). Then the keys of a term with a switch (the
// bond's) while it is on, and any other key a term declares only where it differs from its default.
constexpr const char* kSummaryKeys[] = {"restitution",     "static_friction", "rolling_friction", "rolling_model",
                                        "rolling_damping", "surface_energy",  "damping_model",    "bond"};

void summary_interaction(std::ostringstream& os, const std::string& key, const InteractionParams& p) {
  auto line = [&](const terms::ParamSpec& s) { os << key << "." << s.key << " = " << s.format(s.get(p)) << "\n"; };
  for (const char* k : kSummaryKeys) line(*terms::find_param(k)->spec);
  for (const auto& q : terms::interaction_params()) {
    if (std::find_if(std::begin(kSummaryKeys), std::end(kSummaryKeys),
                     [&](const char* k) { return std::strcmp(k, q.spec->key) == 0; }) != std::end(kSummaryKeys))
      continue;
    const terms::ParamSpec* sw = terms::switch_of(q.term);
    if (sw ? sw->get(p) != 0 : q.spec->get(p) != q.spec->def) line(*q.spec);
  }
}

}  // namespace

std::string soil_bin_spec_summary(const SoilBinSpec& spec) {
  std::ostringstream os;
  os << "length = " << text::fmt(spec.length, 17) << "\n";
  os << "width = " << text::fmt(spec.width, 17) << "\n";
  os << "depth = " << text::fmt(spec.depth, 17) << "\n";
  os << "steel.name = " << spec.steel.name << "\n";
  os << "steel.density = " << text::fmt(spec.steel.density, 17) << "\n";
  os << "steel.shear_modulus = " << text::fmt(spec.steel.shear_modulus, 17) << "\n";
  os << "steel.youngs_modulus = " << text::fmt(spec.steel.youngs_modulus, 17) << "\n";
  os << "steel.poisson = " << text::fmt(spec.steel.poisson, 17) << "\n";
  if (spec.periodic_sides) os << "sides = periodic\n";   // written only when set: older states stay valid
  os << "layers = " << spec.layers.size() << "\n";
  for (std::size_t k = 0; k < spec.layers.size(); ++k) {
    const SoilLayerSpec& L = spec.layers[k];
    const std::string key = "layers." + std::to_string(k);
    os << key << ".name = " << L.name << "\n";
    os << key << ".top = " << text::fmt(L.top, 17) << "\n";
    os << key << ".bottom = " << text::fmt(L.bottom, 17) << "\n";
    os << key << ".material = " << L.soil.name << "\n";
    os << key << ".density = " << text::fmt(L.soil.density, 17) << "\n";
    os << key << ".shear_modulus = " << text::fmt(L.soil.shear_modulus, 17) << "\n";
    os << key << ".youngs_modulus = " << text::fmt(L.soil.youngs_modulus, 17) << "\n";
    os << key << ".poisson = " << text::fmt(L.soil.poisson, 17) << "\n";
    os << "gen." << key << ".moisture = " << text::fmt(L.moisture, 17) << "\n";
    summary_interaction(os, key + ".soil_soil", L.soil_soil);
    summary_interaction(os, key + ".soil_steel", L.soil_steel);
  }
  for (const auto& c : spec.cross) summary_interaction(os, "cross." + c.a + "-" + c.b, c.params);
  os << "gravity = " << text::fmt(spec.gravity.x(), 17) << " " << text::fmt(spec.gravity.y(), 17) << " " << text::fmt(spec.gravity.z(), 17) << "\n";
  os << "dt = " << text::fmt(spec.dt, 17) << "\n";
  os << "rayleigh_fraction = " << text::fmt(spec.rayleigh_fraction, 17) << "\n";
  os << "skin = " << text::fmt(spec.skin, 17) << "\n";
  os << "max_impact_velocity = " << text::fmt(spec.max_impact_velocity, 17) << "\n";
  os << "gen.particle_diameter_mean = " << text::fmt(spec.diameter_mean, 17) << "\n";
  os << "gen.particle_diameter_std = " << text::fmt(spec.diameter_std, 17) << "\n";
  os << "gen.truncation = " << text::fmt(spec.truncation, 17) << "\n";
  os << "gen.coarse_grain_diameter = " << text::fmt(spec.coarse_grain_diameter, 17) << "\n";
  os << "gen.seed = " << spec.seed << "\n";
  os << "gen.threads = " << spec.threads << "\n";
  os << "gen.lattice_gap = " << text::fmt(spec.lattice_gap, 17) << "\n";
  os << "gen.packing_estimate = " << text::fmt(spec.packing_estimate, 17) << "\n";
  os << "gen.overfill_height = " << text::fmt(spec.overfill_height, 17) << "\n";
  os << "gen.settle_ke_per_particle = " << text::fmt(spec.settle_ke_per_particle, 17) << "\n";
  os << "gen.settle_speed = " << text::fmt(spec.settle_speed, 17) << "\n";
  os << "gen.settle_max_steps = " << spec.settle_max_steps << "\n";
  os << "gen.check_every = " << spec.check_every << "\n";
  os << "gen.resettle_time = " << text::fmt(spec.resettle_time, 17) << "\n";
  os << "gen.relax_time = " << text::fmt(spec.relax_time, 17) << "\n";
  os << "gen.form_bonds = " << (spec.form_bonds ? "true" : "false") << "\n";
  os << "gen.settle_surface_energy_factor = " << text::fmt(spec.settle_surface_energy_factor, 17) << "\n";
  os << "gen.settle_friction_factor = " << text::fmt(spec.settle_friction_factor, 17) << "\n";
  os << "gen.settle_rolling_friction_factor = " << text::fmt(spec.settle_rolling_friction_factor, 17) << "\n";
  os << "gen.settle_gravity_factor = " << text::fmt(spec.settle_gravity_factor, 17) << "\n";
  return os.str();
}

namespace {
void put_str(std::string& b, const std::string& s) {
  const std::uint64_t n = s.size();
  b.append(reinterpret_cast<const char*>(&n), sizeof n);
  b.append(s);
}
std::string get_str(const std::string& b, std::size_t& pos, const std::string& path) {
  std::uint64_t n;
  if (pos + sizeof n > b.size()) throw CheckpointError(path + ": truncated soil-bin section");
  std::memcpy(&n, b.data() + pos, sizeof n);
  pos += sizeof n;
  if (n > b.size() - pos) throw CheckpointError(path + ": truncated soil-bin section");
  std::string s = b.substr(pos, n);
  pos += n;
  return s;
}
std::map<std::string, std::string> physics_lines(const std::string& text) {
  std::map<std::string, std::string> m;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    if (line.rfind("gen.", 0) == 0) continue;
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    m[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}
}  // namespace

void save_soil_bin(const std::string& path, const Simulation& sim, const BondModel* bonds, const SoilBinSpec& spec) {
  std::string extra(kExtraMagic, 8);
  put_str(extra, soil_bin_spec_summary(spec));
  std::string bond_state;
  bool has = false;
  if (bonds) {
    bond_state = bonds->serialize();
    has = true;
  }
  extra.push_back(has ? 1 : 0);
  put_str(extra, bond_state);
  write_checkpoint(path, "soil-bin", sim, extra);
}

SoilBinFileInfo load_soil_bin(const std::string& path, const SoilBinSpec& spec, Simulation& sim, BondModel* bonds) {
  setup_soil_bin(spec, sim);
  const std::string extra = read_checkpoint(path, "soil-bin", sim);
  if (extra.size() < 9 || std::memcmp(extra.data(), kExtraMagic, 8) != 0)
    throw CheckpointError(path + ": the soil-bin section is missing or of another version");
  std::size_t pos = 8;
  SoilBinFileInfo info;
  info.spec_summary = get_str(extra, pos, path);
  if (pos >= extra.size()) throw CheckpointError(path + ": truncated soil-bin section");
  info.had_bonds = extra[pos++] != 0;
  const std::string bond_state = get_str(extra, pos, path);
  if (pos != extra.size()) throw CheckpointError(path + ": trailing data in the soil-bin section");
  // the physics must be the one the file was built with
  const auto stored = physics_lines(info.spec_summary), now = physics_lines(soil_bin_spec_summary(spec));
  for (const auto& [k, v] : stored) {
    auto it = now.find(k);
    if (it == now.end())
      throw SoilBinError(path + ": built with " + k + " = " + v + ", which the case does not have");
    if (it->second != v)
      throw SoilBinError(path + ": built with " + k + " = " + v + ", the case has " + it->second);
  }
  for (const auto& [k, v] : now)
    if (!stored.count(k)) throw SoilBinError(path + ": the case has " + k + " = " + v + ", the file does not");
  if (bonds) {
    if (!info.had_bonds) throw SoilBinError(path + ": the file holds no bond state");
    bonds->deserialize(bond_state);
  }
  return info;
}

}  // namespace dem
