#pragma once
// Direct shear test (Hao et al. 2025, Section 2.3.2). The specimen is prepared by
// lab/specimen.hpp (shared with the direct tension test, lab/tension.hpp): a round shear box of two steel rings
// (dem cylinder shells, inner diameter box_diameter, each ring_height high, the lower one on the
// plane z = 0, the upper one from ring_height to 2 ring_height), filled with the layer's soil
// (rained in and settled without cohesion, trimmed to specimen_height, full parameters on),
// loaded by a top platen (a plane facing down) servo-controlled to the normal stress, bonded
// (Bonding V2, dem::BondModel, formed once the specimen is consolidated under the normal stress),
// then sheared by driving the lower ring and the bottom plate along +x at shear_speed while the
// upper ring and the platen stay fixed horizontally.
//
// Measured: normal stress sigma = F_z(platen) / A, shear stress tau = (F_x(upper ring) +
// F_x(platen)) / A (the force the fixed upper half takes, the apparatus' load cell), A = pi D^2/4
// the nominal area (not corrected for the overlap). Shear strength = the peak of tau.
//
// Servo (the platen's vertical velocity, set before every step from the force of the last step):
//   v_z = servo_gain * (d_mean / T_R) * (sigma - sigma_target) / sigma_target,
// clamped to |v_z| <= servo_max_speed; T_R the Rayleigh time of the smallest particle. At 100 %
// error the platen moves servo_gain mean diameters per Rayleigh time (default 0.002: a few
// micrometres a step, well below the contact overlaps at 100 kPa, so it does not ring).
//
// Inertial number: I = gamma_dot d_mean sqrt(rho / sigma_n), gamma_dot = shear_speed / h_band,
// h_band = min(specimen height, 10 d_mean) (the band in which direct shear localises), sigma_n
// the smallest normal stress asked for; a speed with I > max_inertial_number is refused.
#include <functional>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "lab/fit.hpp"
#include "lab/lab_soil.hpp"
#include "lab/specimen.hpp"

namespace lab {

struct ShearSpec {
  LabSoil soil;
  double box_diameter = 0.0618;      // m (the common 61.8 mm ring)
  double ring_height = 0.02;         // m, each ring
  double specimen_height = 0;        // m; 0 = 0.9 x 2 ring_height
  std::vector<double> normal_stress = {100e3};   // Pa
  double shear_speed = 1e-3;         // m/s
  double max_displacement = 0;       // m; 0 = 0.1 box_diameter
  double max_inertial_number = 1e-3;
  double servo_gain = 0.002;
  double servo_max_speed = 0.05;     // m/s
  double consolidation_time = 0.02;  // s, minimum under the servo before bonding
  double consolidation_tolerance = 0.02;   // |sigma/target - 1| (averaged over check_every) to end it
  double relax_time = 0.01;          // s, after the bonds formed, before shearing
  bool bonds = true;
  int record_every = 0;              // steps between rows; 0 = 0.1 mm of displacement
  double min_diameters = 10.0;       // box diameter >= this x d_max
  double min_height_diameters = 6.0; // specimen height >= this x d_max
  void validate() const;             // LabError / std::invalid_argument naming the field
  double band_height() const;
  double inertial_number(double sigma) const;
};

struct ShearSample {
  double displacement = 0;   // m
  double tau = 0, sigma = 0; // Pa, averaged over the record interval
  double platen_z = 0;       // m
};

struct ShearRun {
  double target = 0;         // Pa
  std::vector<ShearSample> samples;
  double peak_tau = 0, peak_displacement = 0;
  double sigma_mean = 0;     // mean sigma during shear, Pa
  double sigma_max_dev = 0;  // largest |sample sigma / target - 1| during shear
  double sigma_rms_dev = 0;
  double inertial_number = 0;
  std::size_t particles = 0, lost = 0;   // lost: centres that left the box (below the rings' joint outside the lower ring, or outside both)
  std::size_t bonds_formed = 0, bonds_broken = 0;
  long long steps = 0, steps_consolidation = 0, steps_shear = 0;
  double specimen_height = 0;   // m, platen height when shearing starts
  double wall_seconds = 0;
};

struct ShearReport {
  std::vector<ShearRun> runs;
  bool has_mohr_coulomb = false;
  MohrCoulomb mc;
  double box_diameters_mean = 0, box_diameters_max = 0, height_diameters_max = 0;
  double dt = 0, rayleigh = 0;
  double wall_seconds = 0;
};

struct ShearProgress {
  std::string stage;
  double target = 0, time = 0, displacement = 0;
  long long steps = 0;
};

using ShearProgressFn = std::function<void(const ShearProgress&)>;
// One specimen at normal stress `sigma` (Pa) in `sim` (empty). The bond model lives only inside
// the call: read `sim` afterwards (summaries), never step it again.
ShearRun run_shear_one(const ShearSpec& spec, double sigma, dem::Simulation& sim, const ShearProgressFn& progress = {});
// One specimen per normal stress, each in a fresh simulation; after_each sees each finished
// simulation (for its summary) before it is destroyed. The Mohr-Coulomb line is fitted with two or
// more normal stresses.
ShearReport run_shear(const ShearSpec& spec, const ShearProgressFn& progress = {},
                      const std::function<void(const dem::Simulation&, const ShearRun&)>& after_each = {});

}  // namespace lab
