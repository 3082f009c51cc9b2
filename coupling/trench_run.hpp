#pragma once
// The trench run loop (issue #4): a shovel mesh driven through a settled soil bin by the
// tractor's SpeedProfile, coupled step by step through coupling::Coupler, with the force trace,
// the data-zone statistics, particle bookkeeping and the end-of-run surface measurements.
// No case parsing and no VTK here: the caller (apps/) sets the parameters and draws pictures from
// the plain views this class exposes.
//
// TRACK (bin frame, DESIGN.md §5: x along travel in [0, length], z = 0 the original surface).
// The tool frame's origin is on the surface above the share tip (tool/shovel.hpp). At the start
// the tip is at x = start_x (normally a little before the bin's front wall, the whole tool
// outside the soil; the walls act on particles only, so the tool passes through the wall plane),
// lowered so its lowest point lies `depth` below z = 0. The tractor then accelerates over
// accel_distance, holds the field speed over hold_distance (the DATA-COLLECTION ZONE: tip x in
// [start_x + accel, start_x + accel + hold]), decelerates over decel_distance and stops; the
// soil then rests for settle_after seconds before the profiles are taken.
//
// FORCES. Every step records the load-cell reading (RigidWorld::sensor_force(): the tractor on
// the shovel, world frame) and the DEM contact-force sum on the tool (ToolLoad::force: the soil
// on the tool). Draft = sensor x (> 0 resisting travel); at constant speed it equals
// -(soil force x). Samples of force.csv are means over sample_interval. Data-zone statistics:
// mean over every step in the zone, std over the samples whose time lies in the zone.
// Vertical force = the soil's vertical force on the tool from the sensor with the shovel's
// weight removed, F_z = -sensor_z + m g (positive: soil pushes the tool up).
//
// PARTICLES. Particles whose centre rises above escape_height (m above z = 0) have left through
// the open top: they are removed and counted (walls are planes, nothing else can leave).
// Mass at the start = mass at the end + escaped mass, exactly (checked by the e2e test).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coupling/coupler.hpp"
#include "coupling/measurements.hpp"
#include "coupling/rigid_world.hpp"
#include "coupling/speed_profile.hpp"
#include "dem/simulation.hpp"
#include "tool/mesh.hpp"
#include "tool/tool_contact.hpp"

namespace coupling {

struct TrenchBin {
  double length = 0, width = 0, depth = 0;   // m (bin frame above)
};

struct TrenchRunParams {
  double depth = 0.18;                 // m, lowest point of the tool below z = 0
  double field_speed = 5.0 / 3.6;      // m/s
  double start_x = -0.005;             // m, tip x at the start
  double accel_distance = 0.1;         // m
  double hold_distance = 0.3;          // m (data-collection zone)
  double decel_distance = 0.1;         // m
  double end_clearance = 0.02;         // m, tip must stop this far before the far end wall
  double settle_after = 0.05;          // s of rest after the tractor stops
  double sample_interval = 1e-3;       // s, force.csv rows (interval means)
  double escape_height = 0.5;          // m above z = 0
  double tool_density = 7850;          // kg/m^3 (steel, DESIGN.md §5)
  int substeps = 1;                    // Bullet sub-steps per DEM step
  double joint_erp = 0.8;
  // measurements
  int stations = 5;
  std::uint64_t station_seed = 1;
  double station_half_window = 0;      // m; 0 = 0.75 x the largest particle diameter
  double profile_bin_width = 0;        // m; 0 = the largest particle diameter
  double ridge_search = 0;             // m; 0 = half the bin width
  double wall_margin = 0;              // m kept free of the side walls in profiles; 0 = 1 diameter
};

struct ForceSample {
  double t = 0;            // s, middle of the interval (end time for the first)
  double tool_x = 0;       // m, tip x at the end of the interval
  dem::Vec3 sensor = dem::Vec3::Zero();   // N, interval mean, tractor on shovel
  dem::Vec3 soil = dem::Vec3::Zero();     // N, interval mean, contact-force sum of the soil on the tool
};

struct VecStats {
  dem::Vec3 mean = dem::Vec3::Zero();
  dem::Vec3 std = dem::Vec3::Zero();
};

struct StationResult {
  Profile before, after;   // profiles at the station before the run and at the end
  double z0 = 0;           // original surface level (mean of `before`), m
  ProfileMeasure measure;  // of `after` against z0
};

struct TrenchResults {
  // data zone
  double zone_t0 = 0, zone_t1 = 0;     // s
  double zone_x0 = 0, zone_x1 = 0;     // tip x, m
  long long zone_steps = 0;
  std::size_t zone_samples = 0;
  VecStats sensor, soil;               // over the zone (std over samples)
  double draft = 0, draft_std = 0;     // N, sensor x
  double draft_dem = 0;                // N, -soil x mean
  double draft_agreement = 0;          // |draft - draft_dem| / |draft_dem|
  double vertical = 0, vertical_std = 0;   // N, soil force z from the sensor (see header)
  double vertical_dem = 0;             // N, soil z mean
  // per term and per layer (means over the zone, soil on the tool)
  dem::Vec3 normal_elastic = dem::Vec3::Zero(), normal_damping = dem::Vec3::Zero(), tangential = dem::Vec3::Zero();
  std::map<int, dem::Vec3> layer_force;
  std::map<int, double> layer_contacts;   // mean acting contacts
  double mean_contacts = 0;
  // surface
  std::vector<StationResult> stations;
  double trench_width = NAN, ridge_height = NAN;   // m, means over the valid stations
  double ridge_left = NAN, ridge_right = NAN;
  double trench_area = NAN, ridge_area = NAN;      // m^2, means
  int valid_stations = 0;
  // bookkeeping
  std::size_t particles_start = 0, particles_end = 0, escaped = 0;
  double mass_start = 0, mass_end = 0, mass_escaped = 0;   // kg
  long long steps = 0;
  double sim_time = 0;   // s of trench run
  double tool_mass = 0;
};

class TrenchRun {
 public:
  /// `sim` holds the settled bin (initialized or not); `mesh` is in the tool frame (see
  /// tool/shovel.hpp), `tool_material` its index in sim.materials (an interaction with every soil
  /// material is required). Throws std::invalid_argument for an inconsistent track (the tool
  /// would hit the far wall, deeper than the bin, zones not positive, ...) or an open mesh.
  TrenchRun(dem::Simulation& sim, tool::TriangleMesh mesh, int tool_material, const TrenchBin& bin,
            const TrenchRunParams& p);
  ~TrenchRun();

  void step();                       // one coupled step with recording
  bool done() const;                 // tractor stopped and settle_after elapsed
  double start_time() const { return t_start_; }
  double end_time() const;           // s, absolute simulation time of done()
  double elapsed() const { return sim_.time - t_start_; }
  long long steps() const { return steps_; }
  /// Measurements at the end (profiles, width, ridges, bookkeeping). Call when done().
  TrenchResults finish();
  /// Data-zone statistics so far (valid while running; finish() fills the rest).
  TrenchResults partial() const;

  // Run-loop state for checkpoints: the tractor clock, the trace, the accumulators, the profiles
  // before the run, the largest particle diameter the measurement defaults derive from, the rigid
  // world's state (RigidWorld::serialize_state()) and the tool's contact state
  // (ToolContact::serialize_state()). The DEM state itself is the caller's (dem/checkpoint.hpp).
  // restore_state() expects `sim` already restored to the state saved with it; it rebuilds the
  // rigid world exactly as the run's start built it (start pose and start time) and then restores
  // its state, so a resumed run continues bit for bit as the uninterrupted one.
  // Save only when can_checkpoint(): right after particles have escaped the simulation's lists
  // are stale until the next step (they are rebuilt then), and that state is not saved.
  std::string serialize_state() const;
  void restore_state(const std::string& s);
  bool can_checkpoint() const { return !lists_dirty_; }
  // tests: fewest near particles for the tool's threaded evaluation
  void set_tool_parallel_min_entries(std::size_t n) { tool_->set_parallel_min_entries(n); }

  // --- plain views for pictures and output ---
  const tool::TriangleMesh& mesh() const { return mesh_; }
  Pose tool_pose() const;
  double tool_x() const;                      // tip x, m
  const std::vector<ForceSample>& trace() const { return trace_; }
  const SpeedProfile& profile() const { return profile_; }
  const TrenchRunParams& params() const { return p_; }
  const TrenchBin& bin() const { return bin_; }
  const std::vector<double>& station_x() const { return stations_x_; }
  double zone_x0() const { return p_.start_x + p_.accel_distance; }
  double zone_x1() const { return zone_x0() + p_.hold_distance; }
  const tool::MeshReport& mesh_report() const { return mesh_report_; }
  const tool::ToolContact& tool() const { return *tool_; }
  const RigidWorld& world() const { return *world_; }
  const dem::Simulation& simulation() const { return sim_; }
  ProfileOptions profile_options() const;
  MeasureOptions measure_options(double z0) const;
  dem::Vec3 sensor_force() const { return world_->sensor_force(); }

 private:
  void make_world(const Pose& tool_pose, double t, const std::string* world_state = nullptr);
  void derive_params();   // p_ from p_in_ and dmax_ (measurement defaults, stations)
  void remove_escaped();
  bool in_zone(double t) const;

  dem::Simulation& sim_;
  tool::TriangleMesh mesh_;
  tool::MeshReport mesh_report_;
  TrenchBin bin_;
  TrenchRunParams p_in_, p_;   // as given / with the defaults filled in
  double dmax_ = 0;
  bool lists_dirty_ = false;   // particles removed in the last step (lists rebuilt next step)
  double t_start_ = 0;
  SpeedProfile profile_;
  Pose pose0_;
  Vec3 mount_tool_ = Vec3::Zero();
  ShovelBody body_;
  std::unique_ptr<tool::ToolContact> tool_;
  std::unique_ptr<RigidWorld> world_;
  std::unique_ptr<Coupler> coupler_;
  // recording
  std::vector<ForceSample> trace_;
  Vec3 acc_sensor_ = Vec3::Zero(), acc_soil_ = Vec3::Zero();
  long long acc_n_ = 0;
  double acc_t0_ = 0;
  // zone accumulators
  long long zone_n_ = 0;
  Vec3 z_sensor_ = Vec3::Zero(), z_soil_ = Vec3::Zero(), z_ne_ = Vec3::Zero(), z_nd_ = Vec3::Zero(),
       z_tan_ = Vec3::Zero();
  double z_contacts_ = 0;
  std::map<int, Vec3> z_layer_;
  std::map<int, double> z_layer_contacts_;
  // bookkeeping
  std::size_t n_start_ = 0, escaped_ = 0;
  double mass_start_ = 0, mass_escaped_ = 0;
  long long steps_ = 0;
  std::vector<double> stations_x_;
  std::vector<Profile> before_;
};

/// Mean of the non-empty bins of a profile (NaN if all empty).
double profile_mean(const Profile& p);

}  // namespace coupling
