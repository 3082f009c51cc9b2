#pragma once
// The bonded specimen of the box tests (direct shear lab/shear.hpp, direct tension lab/tension.hpp),
// prepared one way for both: a round box of two steel rings (dem cylinder shells, inner diameter
// box_diameter, each ring_height high, the lower on the bottom plate z = 0), filled with the
// layer's soil (rained in on a jittered lattice and settled without cohesion), trimmed to
// specimen_height, the layer's full parameters switched on, a top platen servo-controlled to the
// consolidation stress until it holds it, the bonds formed (Bonding V2, dem::BondModel), and
// relaxed under the servo for relax_time.
//
// Servo (the platen's vertical velocity, set before every step from the force of the last step):
//   v_z = servo_gain * (d_mean / T_R) * (sigma - sigma_target) / sigma_target,
// clamped to |v_z| <= servo_max_speed; T_R the Rayleigh time of the smallest particle.
//
// Walls, by index: 0 bottom plate, 1 lower ring, 2 upper ring, 3 platen (BoxWall).
#include <cstddef>
#include <memory>
#include <string>

#include "dem/bonds.hpp"
#include "dem/simulation.hpp"
#include "lab/lab_soil.hpp"

namespace lab {

enum BoxWall { kPlate = 0, kLowerRing = 1, kUpperRing = 2, kPlaten = 3 };

struct BoxSpecimenSpec {
  double box_diameter = 0.0618, ring_height = 0.02;
  double specimen_height = 0;   // m; 0 = 1.8 ring_height
  double servo_gain = 0.002, servo_max_speed = 0.05;
  double consolidation_time = 0.02, consolidation_tolerance = 0.02, relax_time = 0.01;
  bool bonds = true;
  double height() const { return specimen_height > 0 ? specimen_height : 1.8 * ring_height; }
};

// The specimen part of a test's spec (ShearSpec, TensionSpec: the members of the same names).
template <class TestSpec>
BoxSpecimenSpec box_specimen_of(const TestSpec& spec) {
  BoxSpecimenSpec b;
  b.box_diameter = spec.box_diameter;
  b.ring_height = spec.ring_height;
  b.specimen_height = spec.specimen_height;
  b.servo_gain = spec.servo_gain;
  b.servo_max_speed = spec.servo_max_speed;
  b.consolidation_time = spec.consolidation_time;
  b.consolidation_tolerance = spec.consolidation_tolerance;
  b.relax_time = spec.relax_time;
  b.bonds = spec.bonds;
  return b;
}

// The checks of the specimen part that every box test shares: box, rings, specimen height, servo
// and consolidation tolerance. Throws std::invalid_argument "<test>: <key> must ...".
void validate_box_specimen(const BoxSpecimenSpec& spec, const LabSoil& soil, const std::string& test);

struct BoxSpecimen {
  LabSetup su;
  std::unique_ptr<dem::BondModel> bonds;   // null without bonds; refers to the simulation
  double radius = 0, ring_height = 0, height = 0, area = 0;   // m, m, m (trimmed), m^2
  double target = 0;                       // Pa, the servo's
  double servo_speed = 0;                  // m/s at 100 % error, servo_gain d_mean / T_R
  double servo_max_speed = 0;
  double sigma = 0;                        // Pa, platen stress at the last servo call
  long long steps = 0, steps_consolidation = 0;
  std::size_t bonds_formed = 0;
  double platen_z = 0;                     // m, when the preparation ended
  // Sets the platen's velocity from the last step's platen force (records sigma).
  void servo(dem::Simulation& sim);
};

// Prepares the specimen in `sim` (empty) at consolidation stress `target` (Pa). `test` prefixes
// the errors ("lab shear", "lab tension"); progress sees the stages "fill" and "consolidate".
// Throws LabError when the specimen does not settle or consolidate.
BoxSpecimen prepare_box_specimen(const LabSoil& soil, const BoxSpecimenSpec& spec, double target, dem::Simulation& sim,
                                 const std::string& test, const ProgressHook& progress = {});

}  // namespace lab
