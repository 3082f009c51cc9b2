#pragma once
// Direct tension test of a bonded specimen (issue #19: the tensile strength beside the shear
// strength envelope).
//
// Specimen: prepared exactly as the direct shear test prepares its own (lab/specimen.hpp, the
// same code): the round box of two rings filled, trimmed to specimen_height, consolidated under
// the servo platen to consolidation_stress (default 10 kPa: a low stress, as a tension specimen
// is compacted, not loaded), bonded, relaxed.
//
// Then the box is taken away: the platen, both rings and (after the release) the bottom plate are
// removed from the simulation, and the specimen stands free laterally. The choice: a tension test measures what the
// soil carries by itself. Rings left in place would add their wall friction to the grips'
// reactions (particles sliding along a ring as the specimen stretches), hold the specimen's
// lateral contraction and carry part of its weight; a free specimen has none of that, as the
// unconfined bonded-particle specimens of Potyondy & Cundall (2004) and a split-mould soil
// tension test.
//
// Release: first the platen and the rings go; the specimen springs back from the consolidation
// stress on the bottom plate (free upwards and laterally: the bonds, formed without force, hold
// the locked-in contact forces only as the soil's own stresses) and settles (at least
// release_time, then until the kinetic energy is below the lab's settling threshold). Gripping a
// specimen still under the platen's stress would leave that stress on the grips as a preload.
// Then the plate goes, gravity is switched off and the specimen floats free for release_time
// before it is gripped and pulled. Without gravity: the specimen's own weight, over its section,
// is not small against the strength at coarse grains (the 25 mm specimen of 270 mm: ~2 kPa, the
// calibrated surface layer's whole sigma_t), and with it the tension would grow by that much from
// the bottom grip to the top one, so that no single number were the section's strength; gripped
// while standing on the plate, that self-weight compression would stay on the grips as a preload.
//
// Grips: the particles whose centres lie within grip_thickness (default 2 mean diameters) of the
// specimen's bottom (lowest particle bottom) and of its top (highest particle top) are gripped
// (lab/grip.hpp: their velocity prescribed, their rotation held). The bottom grip moves down and
// the top grip up, each at pull_speed / 2, so that the grip separation grows at pull_speed (after
// a linear ramp of the speed over ramp_time, default 0).
//
// Measured, each step: the load of each grip (lab/grip.hpp: contacts and bonds of the specimen on
// the gripped particles, their own weight excluded); the tension T = (T_top + T_bottom) / 2 with
// T_top = -load_top.z and T_bottom = +load_bottom.z (the mean of the two reactions; they differ
// only by inertia, gravity being off); the tensile stress sigma = T / A, A = pi D^2 / 4 the specimen's nominal
// cross-section; the strain = (separation increase) / L0, L0 = the gauge length between the
// grips' inner faces at the start of the pull. Tensile strength sigma_t = the peak of sigma
// (averaged over each record interval). Failure plane: the height (in the specimen as it stood at
// the start of the pull) of the one-mean-diameter slice in which most bonds broke during the pull,
// each bond placed at the midpoint of its two centres.
//
// Quasi-static bound: I = eps_dot d_mean sqrt(rho / sigma_c), eps_dot = pull_speed / L0 (nominal:
// specimen_height - 2 grip_thickness), sigma_c the consolidation stress (the specimen's contact
// stress scale); a pull with I > max_inertial_number is refused, naming pull_speed.
//
// Closed-form bound (strength_bound below): the axial force a plane z can carry through its bonds
// is at most sum over the bonds crossing it of A_b (sigma_max |cos theta| + tau_max |sin theta|)
// (theta: the bond axis to the pull axis; the bond's normal force <= sigma_max A_b and its shear
// force <= tau_max A_b). The least over the planes of the gauge, / A, bounds sigma_t from above
// (JKR adhesion aside). For a lattice of bonded columns pulled along them it is exact:
// sigma_t = n_columns sigma_max pi R_b^2 / A (tests/lab/test_lab_tension.cpp).
#include <functional>
#include <string>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/simulation.hpp"
#include "lab/lab_soil.hpp"
#include "lab/specimen.hpp"

namespace lab {

struct TensionSpec {
  LabSoil soil;
  double box_diameter = 0.0618;          // m, the specimen's diameter (the mould)
  double ring_height = 0.02;             // m, each ring of the mould
  double specimen_height = 0;            // m; 0 = 1.8 ring_height
  double consolidation_stress = 10e3;    // Pa
  double grip_thickness = 0;             // m; 0 = 2 d_mean
  double pull_speed = 1e-3;              // m/s, rate of the grip separation
  double ramp_time = 0;                  // s, linear ramp of the speed at the start of the pull
  double max_strain = 0.05;              // pull until this strain ...
  double stop_fraction = 0.05;           // ... or, after the peak, T < this x peak (0 = never)
  double max_inertial_number = 1e-3;
  double servo_gain = 0.002, servo_max_speed = 0.05;
  double consolidation_time = 0.02, consolidation_tolerance = 0.02, relax_time = 0.01;
  double release_time = 0.01;            // s, least time on the plate after the platen and rings go
  bool bonds = true;
  int record_every = 0;                  // steps between rows; 0 = 500 rows up to max_strain
  double min_diameters = 10.0;           // box diameter >= this x d_max
  double min_height_diameters = 6.0;     // specimen height >= this x d_max
  double min_gauge_diameters = 2.0;      // nominal gauge length >= this x d_max

  double height() const { return specimen_height > 0 ? specimen_height : 1.8 * ring_height; }
  double grip() const { return grip_thickness > 0 ? grip_thickness : 2.0 * soil.mean_diameter(); }
  double gauge_length() const { return height() - 2 * grip(); }   // nominal
  double inertial_number() const;
  void validate() const;                 // LabError / std::invalid_argument naming the key
};

// The pull stage alone, on a prepared specimen in an initialised simulation (no walls needed).
struct PullSpec {
  double area = 0;                 // m^2, the cross-section for the stress
  double grip_thickness = 0;       // m
  double pull_speed = 0;           // m/s
  double ramp_time = 0;            // s
  double max_strain = 0.05;
  double stop_fraction = 0.05;
  double hold_time = 0;            // s, grips held still before the pull
  double slice = 0;                // m, slice of the failure-plane histogram (0 = mean diameter)
  int record_every = 0;            // 0 = 500 rows up to max_strain
  std::string test = "lab tension";
};

struct StrengthBound {
  double bound = 0, ideal = 0;                  // Pa
  double bound_height = 0, ideal_height = 0;    // m, the planes giving them
};

struct TensionSample {
  double separation = 0;           // m, increase of the grip separation
  double strain = 0;
  double force = 0;                // N, mean of the two grips' tensions
  double force_top = 0, force_bottom = 0;   // N
  double stress = 0;               // Pa, force / A
  std::size_t bonds_broken = 0;    // during the pull, so far
};

struct TensionRun {
  std::vector<TensionSample> samples;
  double peak_stress = 0, peak_force = 0, peak_strain = 0, peak_separation = 0;   // the tensile strength is peak_stress
  double start_force = 0;          // N, the tension at the start of the pull (after the release)
  double gauge_length = 0;         // m, L0
  double area = 0;                 // m^2
  double bottom = 0, top = 0;      // m, specimen's lowest bottom and highest top at the pull's start
  std::size_t grip_bottom = 0, grip_top = 0;   // gripped particles
  double inertial_number = 0;
  std::size_t particles = 0, lost = 0;   // lost: centres that left the specimen's envelope
  std::size_t bonds_formed = 0, bonds_broken = 0;   // broken: all, preparation and release included
  std::size_t bonds_broken_release = 0, bonds_broken_pull = 0;
  std::size_t bonds_separated_pull = 0;   // of bonds_broken_pull: by separation (BondParams::break_on_separation)
  std::size_t bonds_crossing_failure = 0;          // bonds broken in the failure slice
  double failure_height = 0;       // m, centre of the failure slice (NaN without broken bonds)
  double failure_height_fraction = 0;   // (failure_height - bottom) / (top - bottom)
  std::vector<std::size_t> broken_by_slice;   // pull breaks per slice from `bottom`
  double slice = 0;                // m
  StrengthBound bound;             // at the start of the pull
  double consolidation_stress = 0, specimen_height = 0;   // Pa, m (platen height at the end of the preparation)
  long long steps = 0, steps_consolidation = 0, steps_release = 0, steps_pull = 0;
  bool stopped_after_peak = false;
  double wall_seconds = 0;
};

struct TensionProgress {
  std::string stage;
  double time = 0, strain = 0;
  long long steps = 0;
};
using TensionProgressFn = std::function<void(const TensionProgress&)>;

// The closed-form values of the header, over planes every slice / 4 within (z0, z1), as stresses
// (/ area). A bond's normal capacity is sigma_max A_b, or less where it would first separate
// (break_on_separation: its tension now + S_n A_b (max_distance - distance)).
//   bound: least over the planes of sum (capacity |cos theta| + tau_max A_b |sin theta|): an upper
//          bound of sigma_t (JKR adhesion aside);
//   ideal: least over the planes of sum capacity |cos theta|: sigma_t if every bond crossing the
//          weakest plane carried its normal capacity at once, along its axis, and nothing else
//          (exact for bonded columns pulled along them; sigma_max x the bonded area fraction).
StrengthBound strength_bound(const dem::Simulation& sim, const dem::BondModel& bonds, double z0, double z1, double slice,
                             double area);

// Grips the bands, releases, pulls; fills the pull's part of the run. `bonds` may be null.
void pull_apart(dem::Simulation& sim, dem::BondModel* bonds, const PullSpec& spec, TensionRun& run,
                const TensionProgressFn& progress = {});

// The whole test in `sim` (empty). The bond model lives only inside the call: read `sim`
// afterwards (summaries), never step it again.
TensionRun run_tension(const TensionSpec& spec, dem::Simulation& sim, const TensionProgressFn& progress = {});

}  // namespace lab
