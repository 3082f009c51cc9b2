#pragma once
// The rigid-body side of the tool: a Bullet (double precision) world with the tractor, a
// kinematic body moved along +x by a SpeedProfile, and the shovel, a dynamic body held to the
// tractor by a stiff fixed joint (btFixedConstraint = a fully locked
// btGeneric6DofSpring2Constraint) whose reaction is the load sensor. Bullet headers stay in
// rigid_world.cpp; this header passes plain Eigen vectors and poses (DESIGN.md §1).
//
// FRAMES. The tool frame is the mesh's frame (tool/); tool_pose() maps it to the world. The
// Bullet body of the shovel sits at its centre of mass with its principal axes (Bullet wants a
// diagonal inertia), so body = tool_pose * [Q | com].
//
// SENSOR SIGN CONVENTION. sensor_force() is the force the tractor exerts ON THE SHOVEL through
// the joint (what a load cell in the mount reads, tension pulling the shovel forward positive
// along +x), world frame, averaged over the Bullet sub-steps of the last step(). At steady
// travel it balances the soil force and gravity: sensor = -(F_soil + m g), so the longitudinal
// reading sensor_force().x() = -F_soil.x() = draft (> 0 while the soil resists the motion).
// sensor_moment() is the joint's moment on the shovel about the mount point (on the shovel).
//
// STEPPING. step(dt) advances by dt in `substeps` fixed Bullet steps of h = dt/substeps, each by
// stepSimulation(h, 0) (one exact internal step, no interpolation, no accumulator). The tool load
// set by set_tool_load() is applied in every sub-step (Bullet clears forces after each).
// Before each sub-step the tractor is placed at its pose at the sub-step's START and given the
// sub-step's mean velocity (x(t+h) - x(t))/h (a pre-tick callback, after Bullet's own kinematic
// update). Bullet's default kinematic handling would place it at the END pose before solving,
// which makes the joint's error correction pull the shovel one step ahead of the tractor; with
// the start pose and the mean velocity the shovel follows the analytic motion to round-off.
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "coupling/speed_profile.hpp"
#include "dem/types.hpp"
#include "tool/mesh.hpp"

namespace coupling {

using dem::Mat3;
using dem::Vec3;
using Pose = Eigen::Isometry3d;

struct ShovelBody {
  double mass = 0;                    ///< kg
  Vec3 com_tool = Vec3::Zero();       ///< centre of mass, tool frame, m
  Mat3 inertia_com = Mat3::Zero();    ///< kg m^2 about the centre of mass, tool-frame axes
  static ShovelBody from(const tool::MassProperties& mp);
};

struct RigidWorldParams {
  ShovelBody shovel;
  Pose tool_pose = Pose::Identity();  ///< initial tool frame -> world
  Vec3 mount_tool = Vec3::Zero();     ///< joint pivot (load-sensor point), tool frame
  Vec3 gravity = Vec3::Zero();        ///< on the shovel only, m/s^2 (the tractor is kinematic)
  SpeedProfile profile;               ///< tractor travel along +x
  double start_time = 0;              ///< s, the world's clock at construction
  int substeps = 1;                   ///< Bullet steps per step(dt)
  int solver_iterations = 100;        ///< sequential-impulse iterations
  double joint_erp = 0.8;             ///< position error corrected per step (stop ERP), (0, 1]
  double joint_cfm = 0;               ///< constraint force mixing (softness), >= 0
};

class RigidWorld {
 public:
  explicit RigidWorld(const RigidWorldParams& p);   // throws std::invalid_argument
  ~RigidWorld();
  RigidWorld(const RigidWorld&) = delete;
  RigidWorld& operator=(const RigidWorld&) = delete;

  /// External load on the shovel for the next step(): world force (through the centre of mass)
  /// and torque about the centre of mass. Held until replaced.
  void set_tool_load(const Vec3& force, const Vec3& torque_about_com);
  void step(double dt);

  double time() const { return time_; }
  Pose tool_pose() const;
  Vec3 tool_com() const;                 ///< world
  Vec3 tool_velocity() const;            ///< of the centre of mass, world, m/s
  Vec3 tool_angular_velocity() const;    ///< world, rad/s
  Vec3 tractor_position() const;         ///< the tractor's side of the mount, world
  Vec3 tractor_velocity() const;
  Vec3 mount_position() const;           ///< the shovel's side of the mount, world
  Vec3 sensor_force() const;             ///< see the sign convention above, N
  Vec3 sensor_torque_com() const;        ///< joint torque on the shovel about its COM, N m
  Vec3 sensor_moment() const;            ///< joint moment on the shovel about the mount point, N m
  const ShovelBody& shovel() const { return p_.shovel; }
  const RigidWorldParams& params() const { return p_; }

  /// Everything a step depends on that is not fixed at construction, for checkpoints: the clock,
  /// both bodies' transforms, interpolation transforms and (interpolation) velocities, the held
  /// tool load, the last sensor reading and the solver's random seed. Bullet keeps nothing else
  /// between steps for this world: the joint is not warm-started (convertJoints() zeroes its
  /// applied impulses and the feedback every step), the joint's frames and limits are recomputed
  /// from the transforms, forces are cleared after each step, the bodies never collide (no
  /// manifolds), and the world inverse inertia is a function of the transform
  /// (updateInertiaTensor). restore_state() on a world constructed with the SAME params as the
  /// saved one (tool_pose and start_time of the run's start, not of the interruption) continues
  /// bit for bit as the saved world would.
  std::string serialize_state() const;
  void restore_state(const std::string& s);   // throws std::runtime_error on a bad state

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RigidWorldParams p_;
  double time_ = 0;
  Vec3 load_f_ = Vec3::Zero(), load_t_ = Vec3::Zero();
  Vec3 sensor_f_ = Vec3::Zero(), sensor_t_ = Vec3::Zero();
  Vec3 mount0_ = Vec3::Zero();   // world mount point at the start
  Pose tool_body_ = Pose::Identity();   // tool frame -> body frame placement: body = tool * this
  Pose tractor_pose(double t) const;
  friend struct RigidWorldTick;
};

}  // namespace coupling
