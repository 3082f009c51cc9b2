#include "lab/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace lab {

using dem::Vec3;

void BoxSpecimen::servo(dem::Simulation& s) {
  sigma = s.wall_force(kPlaten).z() / area;
  const double e = (sigma - target) / target;
  const double v = std::clamp(servo_speed * e, -servo_max_speed, servo_max_speed);
  s.walls[kPlaten].velocity = Vec3(0, 0, v);
}

void validate_box_specimen(const BoxSpecimenSpec& spec, const LabSoil& soil, const std::string& test) {
  auto bad = [&](const std::string& f, const std::string& w) { throw std::invalid_argument(test + ": " + f + " " + w); };
  if (!(spec.box_diameter > 0)) bad("box_diameter", "must be > 0");
  if (!(spec.ring_height > 0)) bad("ring_height", "must be > 0");
  if (!(spec.specimen_height >= 0)) bad("specimen_height", "must be >= 0");
  const double hs = spec.height();
  if (!(hs > spec.ring_height + soil.max_diameter() && hs < 2 * spec.ring_height))
    bad("specimen_height", "must lie between ring_height + d_max and 2 ring_height (the platen inside the upper ring)");
  if (!(spec.servo_gain > 0)) bad("servo_gain", "must be > 0");
  if (!(spec.servo_max_speed > 0)) bad("servo_max_speed", "must be > 0");
  if (!(spec.consolidation_tolerance > 0 && spec.consolidation_tolerance < 1))
    bad("consolidation_tolerance", "must be in (0, 1)");
}

BoxSpecimen prepare_box_specimen(const LabSoil& soil, const BoxSpecimenSpec& spec, double target, dem::Simulation& sim,
                                 const std::string& test, const ProgressHook& progress) {
  BoxSpecimen sp;
  sp.target = target;
  sp.su = setup_lab(soil, sim, spec.bonds && soil.layer.soil_soil.bond.enabled);
  const LabSetup& su = sp.su;
  const double R = 0.5 * spec.box_diameter, h = spec.ring_height;
  const double hs = spec.height();
  sp.radius = R;
  sp.ring_height = h;
  sp.area = std::numbers::pi * R * R;
  const double dmax = soil.max_diameter();

  auto plane = [&](const char* name, Vec3 p, Vec3 n) {
    dem::Wall w;
    w.name = name;
    w.type = dem::WallType::Plane;
    w.material = su.steel;
    w.point = p;
    w.normal = n;
    sim.walls.push_back(w);
  };
  auto ring = [&](const char* name, double z0) {
    dem::Wall w;
    w.name = name;
    w.type = dem::WallType::Cylinder;
    w.material = su.steel;
    w.base = Vec3(0, 0, z0);
    w.axis = Vec3::UnitZ();
    w.radius = R;
    w.height = h;
    sim.walls.push_back(w);
  };
  plane("bottom_plate", Vec3::Zero(), Vec3::UnitZ());
  ring("lower_ring", 0.0);
  ring("upper_ring", h);

  // fill to above the specimen height (trimmed after settling)
  LabRng rng(soil.seed);
  const double fill = hs + 2 * dmax;
  install_lab_interactions(soil, su, sim, true);
  fill_cylinder(soil, su, sim, 0, 0, R, 0.0, particles_for(soil, R, fill), rng);
  double top = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) top = std::max(top, sim.particles.x[i].z() + sim.particles.radius[i]);
  plane("platen", Vec3(0, 0, top + dmax), -Vec3::UnitZ());
  const double fall = std::sqrt(2 * top / std::max(1e-9, -soil.gravity.z()));
  if (spec.bonds && soil.layer.soil_soil.bond.enabled) sp.bonds = std::make_unique<dem::BondModel>(sim, soil.seed);
  sim.initialize();
  const double thr = soil.ke_threshold();
  SettleResult r1 = settle(sim, "fill", 1.2 * fall, thr, soil.max_stage_steps, soil.check_every, {}, progress);
  sp.steps += r1.steps;

  // trim at the specimen height, platen onto the specimen, full parameters
  std::vector<char> drop(sim.particles.size(), 0);
  double ztop = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3& x = sim.particles.x[i];
    drop[i] = (x.z() > hs - sim.particles.radius[i] || std::hypot(x.x(), x.y()) > R) ? 1 : 0;
    if (!drop[i]) ztop = std::max(ztop, x.z() + sim.particles.radius[i]);
  }
  remove_particles(sim, drop);
  {
    dem::Simulation::State st = sim.capture();
    st.wall_point[kPlaten] = Vec3(0, 0, ztop + 0.05 * soil.mean_diameter());
    st.wall_shift[kPlaten] = Vec3::Zero();
    sim.walls[kPlaten].point = st.wall_point[kPlaten];
    sim.restore(std::move(st));
  }
  install_lab_interactions(soil, su, sim, false);
  sp.height = ztop;

  sp.servo_speed = spec.servo_gain * soil.mean_diameter() / su.time_step.rayleigh;
  sp.servo_max_speed = spec.servo_max_speed;

  // consolidation under the servo
  {
    double acc = 0;
    int n = 0;
    long long s = 0;
    const double t0 = sim.time;
    for (;;) {
      sp.servo(sim);
      sim.step();
      ++s;
      acc += sim.wall_force(kPlaten).z() / sp.area;
      ++n;
      if (s % soil.check_every == 0) {
        const double mean = acc / n;
        acc = 0;
        n = 0;
        if (progress) progress("consolidate", sim.time, s);
        if (!std::isfinite(mean)) throw LabError(test + ": the platen force is not finite (unstable; reduce dt)");
        if (sim.time - t0 >= spec.consolidation_time && std::abs(mean / target - 1) < spec.consolidation_tolerance) break;
        if (s >= soil.max_stage_steps) {
          std::ostringstream os;
          os << test << ": the specimen did not consolidate to " << target / 1e3 << " kPa within " << s
             << " steps (mean normal stress " << mean / 1e3 << " kPa); raise servo_gain or max_stage_steps";
          throw LabError(os.str());
        }
      }
    }
    sp.steps_consolidation = s;
    sp.steps += s;
  }
  if (sp.bonds) {
    sp.bonds_formed = sp.bonds->form_bonds();
    const double t0 = sim.time;
    while (sim.time - t0 < spec.relax_time) {
      sp.servo(sim);
      sim.step();
      ++sp.steps;
    }
  }
  sp.platen_z = sim.walls[kPlaten].point.z();
  sp.height = sp.platen_z;
  return sp;
}

}  // namespace lab
