#pragma once
// The trench case (`trench-simulation run`): the soil bin, the tool, the track and the
// measurements (README "The trench run"). Strict TOML (DESIGN.md §6): unknown keys are errors,
// every error names file, line and key.
//
//   include = "FILE.toml"  # optional (or a list): merged under this file (case_io/case_reader.hpp),
//                          # e.g. calibrated [[soil_bin.layers]] shared by several cases
//   [soil_bin]            # as for `trench-simulation soil-bin` (case_io/soil_bin_case.hpp); the bin
//   ...                   # is built at the start of the run unless [trench] soil_bin_file is set
//   [tool]
//   mesh = "shovel.stl"   # relative to the case file; absent = the default shovel (embedded)
//   unit_scale = 1.0      # file units -> m (0.001 for a file in mm)
//   depth = 0.18          # m, lowest point of the tool below the original surface
//   density = 7850        # kg/m^3
//   [trench]
//   speed_kmh = 5.0       # or field_speed (m/s)
//   start_x = -0.005  accel_distance = 0.1  hold_distance = 0.3  decel_distance = 0.1   # m
//   settle_after = 0.05  sample_interval = 1e-3  escape_height = 0.5  end_clearance = 0.02
//   substeps = 1  joint_erp = 0.8  soil_bin_file = "bin/soil_bin.bin" (optional)
//   [measure]
//   stations = 5  seed = 1  half_window = 0 (auto)  bin_width = 0 (auto)  ridge_search = 0 (auto)
//   wall_margin = 0 (auto)
//   [output]
//   pictures = true  snapshot_times = []  (s after the tool starts; empty = data-zone start,
//   middle and end)  paraview_interval = 0.05 (s; 0 = start and end only)  image_width = 1600
//   image_height = 900  log_every = 10 (s between plain log lines off a terminal)
//   [[effects]]           # candidate effects of the mismatch diagnosis (diagnosis/effects.hpp),
//   name = "hard_pan"     # any number, applied once the bin is ready, before the run, in the
//   top = 0.12            # effects' own order; every other key is one of the effect's parameters
//   bottom = 0.18         # (unknown keys and values outside the bounds are errors)
#include <string>
#include <vector>

#include "case_io/case_reader.hpp"
#include "coupling/trench_run.hpp"
#include "dem/soil_bin.hpp"
#include "diagnosis/effects.hpp"

namespace trench::cases {

struct TrenchOutputSpec {
  bool pictures = true;
  std::vector<double> snapshot_times;   // s after the start of the tool's travel
  double paraview_interval = 0.05;      // s
  int image_width = 1600, image_height = 900;
  double log_every = 10;                // s
};

struct TrenchCase {
  std::string path;            // the file, or a label for the embedded case
  std::string dir;             // folder that relative paths are resolved against
  dem::SoilBinSpec spec = dem::SoilBinSpec::paper_defaults();
  std::string soil_bin_file;   // resolved path, or empty (build the bin)
  std::string mesh;            // resolved path, or empty (the default shovel)
  double mesh_scale = 1.0;
  coupling::TrenchRunParams run;
  TrenchOutputSpec output;
  std::vector<diagnosis::Effect> effects;   // [[effects]], in the order listed
};

// From a file.
void load_trench_case(const std::string& path, TrenchCase& out);
// From text (the embedded default): `label` names it in errors, `dir` resolves relative paths.
void load_trench_case_text(const std::string& text, const std::string& label, const std::string& dir,
                           TrenchCase& out);

}  // namespace trench::cases
