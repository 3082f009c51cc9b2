#pragma once
// The soil-bin case (`trench-simulation soil-bin`): one strict [soil_bin] table (DESIGN.md §6)
// with optional [soil_bin.steel], [[soil_bin.layers]] and [[soil_bin.cross_layers]] tables.
// Every value not given keeps the paper's default (dem::SoilBinSpec::paper_defaults()).
//
//   [soil_bin]
//   length = 1.2  width = 0.6  depth = 0.21            # m
//   particle_diameter_mean = 2.5e-3  particle_diameter_std = 0.25e-3  truncation = 2.0
//   coarse_grain_diameter = 0.01                        # m, optional (field-scale runs)
//   seed = 1  threads = 1  dt = 0 (automatic)  rayleigh_fraction = 0.15
//   settle_ke_per_particle = 1e-9 (J; default 1/2 m (settle_speed)^2)  settle_max_steps = 400000
//   ... (see read_soil_bin for the full list)
//   [[soil_bin.layers]]    # top-down; name surface/middle/deep starts from the paper's layer
//   name = "surface"  top = 0.0  bottom = 0.06  material = "soil_surface"
//   rolling_friction = 0.2  surface_energy = 9.981  bond_normal_stiffness = 1.703e8 ...
//   steel_static_friction = 0.396 ...  (soil-steel keys carry the steel_ prefix)
//   [[soil_bin.cross_layers]]   # instead of the mixing rule for one pair of layers
//   a = "surface"  b = "middle"  surface_energy = 8.0 ...
#include <nlohmann/json.hpp>
#include <string>

#include "case_io/case_reader.hpp"
#include "dem/soil_bin.hpp"

namespace trench::cases {

// Reads the [soil_bin] table into spec (starting from whatever spec holds, normally the paper's
// defaults). Throws CaseError naming file, line and key.
void read_soil_bin(TableReader& r, dem::SoilBinSpec& spec);

struct SoilBinCase {
  dem::SoilBinSpec spec = dem::SoilBinSpec::paper_defaults();
  std::string path;
};

// Reads a whole soil-bin case file (only [soil_bin] at the top level).
void load_soil_bin_case(const std::string& path, SoilBinCase& out);

}  // namespace trench::cases

namespace trench::cases {
// The build report, the resolved parameters and the choices not in the paper, as JSON.
nlohmann::json soil_bin_report_json(const dem::SoilBinSpec& spec, const dem::SoilBinReport& r);
}  // namespace trench::cases
