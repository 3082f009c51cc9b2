#pragma once
// The explicit-scene case (`trench-simulation scene`): [simulation], [[materials]],
// [[interactions]], [[particles]], [[walls]]. The section readers are shared with the other
// case kinds (soil bin, trench, lab).
#include <limits>
#include <string>

#include "case_io/case_reader.hpp"
#include "dem/simulation.hpp"

namespace trench::cases {

struct RunControl {
  double duration = 0;          // s
  double output_interval = 0;   // s (0 = only the final state)
  unsigned long long seed = 1;
  // [simulation] bond_formation_time, s (Bonding V2): NaN = not given (then 0 when some interaction
  // has bond parameters, else no bonds); < 0 = never.
  double bond_formation_time = std::numeric_limits<double>::quiet_NaN();
};

void read_simulation(TableReader& r, dem::SimulationParams& p, RunControl& rc);
void read_materials(const toml::array* a, const std::string& file, dem::MaterialTable& m);
void read_interactions(const toml::array* a, const std::string& file, dem::MaterialTable& m);
void read_walls(const toml::array* a, const std::string& file, const dem::MaterialTable& m,
                std::vector<dem::Wall>& walls);

struct SceneCase {
  dem::Simulation sim;
  RunControl run;
  std::string path;
};

// Reads the whole scene; throws CaseError naming file, line and key.
void load_scene(const std::string& path, SceneCase& out);

}  // namespace trench::cases
