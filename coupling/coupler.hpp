#pragma once
// Ties a dem::Simulation, a tool::ToolContact and a RigidWorld together, one DEM step at a time.
// Knows nothing of soil bins or cases (the trench run loop is built on top of it).
//
// Order of one Coupler::step(), from time t_n to t_n+1:
//   1. the tool load of the last DEM force pass (particles and tool both at t_n) goes to Bullet:
//      force through the shovel's centre of mass and the moment about it;
//   2. Bullet advances the shovel (and the tractor) to t_n+1;
//   3. the shovel's pose and velocity at t_n+1 go to the ToolContact;
//   4. the DEM steps to t_n+1: its force pass sees particles and tool at t_n+1 and leaves the new
//      tool load for the next step.
// So forces and positions are always evaluated at the same instant on both sides. The
// ToolContact's reference point is set to the shovel's centre of mass (tool frame), so its
// moment is the torque Bullet needs.
#include "coupling/rigid_world.hpp"
#include "dem/simulation.hpp"
#include "tool/tool_contact.hpp"

namespace coupling {

class Coupler {
 public:
  /// Attaches `tool` to `sim` if it is not yet attached, syncs the tool's pose, velocity and
  /// reference point from `world`, and initialises `sim` if needed (which computes the first
  /// tool load). Construct it before the simulation's first step. The clocks of `sim` and
  /// `world` must agree (throws std::invalid_argument).
  Coupler(dem::Simulation& sim, tool::ToolContact& tool, RigidWorld& world);

  void step();
  void run(long long steps);

  const tool::ToolLoad& tool_load() const { return tool_.load(); }
  dem::Simulation& simulation() { return sim_; }
  tool::ToolContact& tool() { return tool_; }
  RigidWorld& world() { return world_; }

 private:
  void sync_tool();
  dem::Simulation& sim_;
  tool::ToolContact& tool_;
  RigidWorld& world_;
};

}  // namespace coupling
