#pragma once
// Angle of repose by the lifted-cylinder ("bucket lifting") method, Hao et al. (2025) Section
// 2.3.1: a steel tube (dem cylinder shell, open at both ends) stands on a steel plate (the plane
// z = 0), is filled with the layer's soil (rained in on a lattice and settled without cohesion,
// like the soil bin, then the full parameters are switched on and the fill re-settles), and is
// lifted at lift_speed until its lower rim is one d_max above the highest particle; the pile then
// comes to rest (kinetic energy per particle below the threshold) and its surface is measured in
// `planes` vertical planes through the axis (lab/fit.hpp measure_pile).
#include <functional>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "lab/fit.hpp"
#include "lab/lab_soil.hpp"

namespace lab {

// The size rule of the lab tests: a dimension must be at least 10 (largest) particle diameters.
// Throws LabError naming `what` and the numbers.
void check_size(const std::string& what, double size, double d_max, double min_diameters = 10.0);

struct AorSpec {
  LabSoil soil;
  double cylinder_diameter = 0.05;   // m, inner
  double cylinder_height = 0;        // m; 0 = 1.25 x fill_height
  double fill_height = 0.05;         // m, target settled height of the fill
  double lift_speed = 0.05;          // m/s
  double min_diameters = 10.0;       // size rule
  double resettle_time = 0.02;       // s, minimum after the cohesion is switched on
  double rest_time = 0.05;           // s, minimum after the lift ends
  PileOptions pile;
  void validate() const;             // LabError / std::invalid_argument naming the field
};

struct AorProgress {
  std::string stage;
  double time = 0;
  long long steps = 0;
};

struct AorReport {
  PileResult pile;
  std::size_t particles = 0, generated = 0;
  double cylinder_height = 0;        // m, used: at least the fill lattice's top + d_max
  double fill_height_settled = 0;    // m, highest top after the fill settled
  double cylinder_diameters_mean = 0, cylinder_diameters_max = 0;   // D / d_mean, D / d_max
  double dt = 0, rayleigh = 0;
  long long steps = 0;
  long long steps_fill = 0, steps_lift = 0, steps_rest = 0;
  double simulated_time = 0, lift_distance = 0;
  double ke_per_particle = 0, threshold = 0;
  double wall_seconds = 0;
};

// Runs the test in `sim` (empty). progress (optional) gets a call every check_every steps.
AorReport run_aor(const AorSpec& spec, dem::Simulation& sim,
                  const std::function<void(const AorProgress&)>& progress = {});

}  // namespace lab
