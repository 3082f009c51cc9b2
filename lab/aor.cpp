#include "lab/aor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace lab {

using dem::Vec3;

void check_size(const std::string& what, double size, double d_max, double min_diameters) {
  if (!(d_max > 0)) throw LabError("lab: " + what + ": the particle diameter must be > 0");
  const double n = size / d_max;
  if (!(n >= min_diameters * (1 - 1e-9))) {   // a tolerance for 0.045 / 0.0045 = 9.99...
    char b[400];
    std::snprintf(b, sizeof b,
                  "lab: %s = %.4g m is %.2f particle diameters (d_max = %.4g m); at least %.3g are needed (use a "
                  "larger %s or smaller / coarse-grained particles)",
                  what.c_str(), size, n, d_max, min_diameters, what.c_str());
    throw LabError(b);
  }
}

void AorSpec::validate() const {
  soil.validate();
  auto bad = [](const std::string& f, const std::string& w) { throw std::invalid_argument("lab aor: " + f + " " + w); };
  if (!(cylinder_diameter > 0)) bad("cylinder_diameter", "must be > 0");
  if (!(fill_height > 0)) bad("fill_height", "must be > 0");
  if (!(cylinder_height >= 0)) bad("cylinder_height", "must be >= 0");
  if (cylinder_height > 0 && cylinder_height < fill_height) bad("cylinder_height", "must be >= fill_height");
  if (!(lift_speed > 0)) bad("lift_speed", "must be > 0");
  if (pile.planes < 8) bad("planes", "must be >= 8");
  check_size("cylinder_diameter", cylinder_diameter, soil.max_diameter(), min_diameters);
}

AorReport run_aor(const AorSpec& spec, dem::Simulation& sim, const std::function<void(const AorProgress&)>& progress) {
  spec.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  AorReport rep;
  const LabSoil& soil = spec.soil;
  LabSetup su = setup_lab(soil, sim, false);   // the pile forms no bonds
  const double R = 0.5 * spec.cylinder_diameter;
  const double H = spec.cylinder_height > 0 ? spec.cylinder_height : 1.25 * spec.fill_height;
  dem::Wall plate;
  plate.name = "plate";
  plate.type = dem::WallType::Plane;
  plate.material = su.steel;
  plate.point = Vec3::Zero();
  plate.normal = Vec3::UnitZ();
  sim.walls.push_back(plate);
  dem::Wall tube;
  tube.name = "cylinder";
  tube.type = dem::WallType::Cylinder;
  tube.material = su.steel;
  tube.base = Vec3::Zero();
  tube.axis = Vec3::UnitZ();
  tube.radius = R;
  tube.height = H;
  tube.velocity = Vec3::Zero();
  sim.walls.push_back(tube);
  const std::size_t tube_index = sim.walls.size() - 1;
  rep.dt = sim.params.dt;
  rep.rayleigh = su.time_step.rayleigh;
  rep.cylinder_diameters_mean = spec.cylinder_diameter / soil.mean_diameter();
  rep.cylinder_diameters_max = spec.cylinder_diameter / soil.max_diameter();
  rep.threshold = soil.ke_threshold();

  // fill (the lattice may rise above the tube: those particles fall into it)
  LabRng rng(soil.seed);
  const std::size_t count = particles_for(soil, R, spec.fill_height);
  install_lab_interactions(soil, su, sim, true);
  rep.generated = fill_cylinder(soil, su, sim, 0, 0, R, 0.0, count, rng);
  double top = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) top = std::max(top, sim.particles.x[i].z());
  // the tube holds the whole lattice: a particle raining onto a lower rim would stay there and
  // ride up with the tube
  sim.walls[tube_index].height = std::max(H, top + soil.max_diameter());
  rep.cylinder_height = sim.walls[tube_index].height;
  const double fall = std::sqrt(2 * top / std::max(1e-9, -soil.gravity.z()));
  ProgressHook ph;
  if (progress) ph = [&](const std::string& st, double t, long long s) { progress({st, t, s}); };
  sim.initialize();
  SettleResult r1 = settle(sim, "fill", 1.2 * fall, rep.threshold, soil.max_stage_steps, soil.check_every, {}, ph);
  // particles that escaped over the rim (the lattice starts inside, so none should) are removed
  std::vector<char> drop(sim.particles.size(), 0);
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    drop[i] = std::hypot(sim.particles.x[i].x(), sim.particles.x[i].y()) > R ? 1 : 0;
  remove_particles(sim, drop);
  install_lab_interactions(soil, su, sim, false);
  SettleResult r2 = settle(sim, "resettle", spec.resettle_time, rep.threshold, soil.max_stage_steps, soil.check_every, {}, ph);
  rep.steps_fill = r1.steps + r2.steps;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    rep.fill_height_settled = std::max(rep.fill_height_settled, sim.particles.x[i].z() + sim.particles.radius[i]);

  // lift
  rep.lift_distance = rep.fill_height_settled + soil.max_diameter();
  const double t_lift = rep.lift_distance / spec.lift_speed;
  {
    dem::Simulation::State st = sim.capture();
    dem::Wall& w = sim.walls[tube_index];
    w.velocity = Vec3(0, 0, spec.lift_speed);
    w.start_time = sim.time;
    w.end_time = sim.time + t_lift;
    sim.restore(std::move(st));
  }
  const long long lift_steps = static_cast<long long>(std::ceil(t_lift / sim.params.dt));
  for (long long s = 0; s < lift_steps; ++s) {
    sim.step();
    if (progress && (s + 1) % soil.check_every == 0) progress({"lift", sim.time, s + 1});
    if ((s + 1) % soil.check_every == 0 && !std::isfinite(sim.kinetic_energy()))
      throw LabError("lab aor: the kinetic energy is not finite during the lift (unstable; reduce dt)");
  }
  rep.steps_lift = lift_steps;
  SettleResult r3 = settle(sim, "rest", spec.rest_time, rep.threshold, soil.max_stage_steps, soil.check_every, {}, ph);
  rep.steps_rest = r3.steps;
  rep.ke_per_particle = r3.ke_per_particle;
  rep.steps = rep.steps_fill + rep.steps_lift + rep.steps_rest;
  rep.simulated_time = sim.time;
  rep.particles = sim.particles.size();
  rep.pile = measure_pile(sim.particles.x, sim.particles.radius, 0, 0, 0, soil.mean_diameter(), spec.pile);
  // A fill that keeps the tube's shape has no angle of repose: the flank fit would measure the
  // slope of the column's top (a few degrees) and pass it off as an angle.
  const double column_extent = 0.5 * spec.cylinder_diameter + soil.max_diameter();
  if (rep.pile.valid_flanks > 0 && rep.pile.mean_extent < column_extent) {
    char b[400];
    std::snprintf(b, sizeof b,
                  "lab aor: the fill stood as a column: the pile reaches %.4g m from the axis on average, within the "
                  "tube's radius plus one d_max (%.4g m), so it has no angle of repose (the flank fit would give %.3g deg); "
                  "the cohesion (surface_energy) is too strong for this particle size",
                  rep.pile.mean_extent, column_extent, rep.pile.angle_deg);
    throw LabError(b);
  }
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace lab
