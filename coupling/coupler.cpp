#include "coupling/coupler.hpp"

#include <cmath>
#include <stdexcept>

namespace coupling {

Coupler::Coupler(dem::Simulation& sim, tool::ToolContact& tool, RigidWorld& world)
    : sim_(sim), tool_(tool), world_(world) {
  if (std::abs(sim.time - world.time()) > 1e-12 * std::max(1.0, std::abs(sim.time)))
    throw std::invalid_argument("coupler: the DEM clock and the rigid world's clock differ");
  tool_.set_reference_point(world.shovel().com_tool);
  sync_tool();
  if (!tool_.attached()) tool_.attach(sim_);
  if (!sim_.initialized()) sim_.initialize();
}

void Coupler::sync_tool() {
  tool_.set_pose(world_.tool_pose());
  tool_.set_velocity(world_.tool_velocity(), world_.tool_angular_velocity());
}

void Coupler::step() {
  const tool::ToolLoad& L = tool_.load();
  world_.set_tool_load(L.force, L.moment);
  world_.step(sim_.params.dt);
  sync_tool();
  sim_.step();
}

void Coupler::run(long long steps) {
  for (long long s = 0; s < steps; ++s) step();
}

}  // namespace coupling
