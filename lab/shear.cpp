#include "lab/shear.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>

#include "dem/bonds.hpp"
#include "lab/aor.hpp"   // check_size

namespace lab {

using dem::Vec3;

double ShearSpec::band_height() const {
  const double hs = specimen_height > 0 ? specimen_height : 1.8 * ring_height;
  return std::min(hs, 10.0 * soil.mean_diameter());
}

double ShearSpec::inertial_number(double sigma) const {
  const double gd = shear_speed / band_height();
  return gd * soil.mean_diameter() * std::sqrt(soil.layer.soil.density / sigma);
}

void ShearSpec::validate() const {
  soil.validate();
  auto bad = [](const std::string& f, const std::string& w) { throw std::invalid_argument("lab shear: " + f + " " + w); };
  if (!(box_diameter > 0)) bad("box_diameter", "must be > 0");
  if (!(ring_height > 0)) bad("ring_height", "must be > 0");
  if (!(specimen_height >= 0)) bad("specimen_height", "must be >= 0");
  const double hs = specimen_height > 0 ? specimen_height : 1.8 * ring_height;
  if (!(hs > ring_height + soil.max_diameter() && hs < 2 * ring_height))
    bad("specimen_height", "must lie between ring_height + d_max and 2 ring_height (the platen inside the upper ring)");
  if (normal_stress.empty()) bad("normal_stress", "needs at least one value");
  for (double s : normal_stress)
    if (!(s > 0)) bad("normal_stress", "values must be > 0");
  if (!(shear_speed > 0)) bad("shear_speed", "must be > 0");
  if (!(max_displacement >= 0)) bad("max_displacement", "must be >= 0");
  if (!(max_inertial_number > 0)) bad("max_inertial_number", "must be > 0");
  if (!(servo_gain > 0)) bad("servo_gain", "must be > 0");
  if (!(servo_max_speed > 0)) bad("servo_max_speed", "must be > 0");
  if (!(consolidation_tolerance > 0 && consolidation_tolerance < 1)) bad("consolidation_tolerance", "must be in (0, 1)");
  if (record_every < 0) bad("record_every", "must be >= 0");
  check_size("box_diameter", box_diameter, soil.max_diameter(), min_diameters);
  check_size("specimen_height", hs, soil.max_diameter(), min_height_diameters);
  const double smin = *std::min_element(normal_stress.begin(), normal_stress.end());
  const double I = inertial_number(smin);
  if (I > max_inertial_number) {
    char b[400];
    std::snprintf(b, sizeof b,
                  "lab shear: shear_speed = %.4g m/s is not quasi-static: inertial number I = gamma_dot d sqrt(rho / "
                  "sigma_n) = %.3g at sigma_n = %.4g kPa exceeds max_inertial_number = %.3g (gamma_dot = v / %.4g m); "
                  "the largest admissible speed is %.3g m/s",
                  shear_speed, I, smin / 1e3, max_inertial_number, band_height(), shear_speed * max_inertial_number / I);
    throw LabError(b);
  }
}

namespace {
enum WallId { Plate = 0, Lower = 1, Upper = 2, Platen = 3 };
}

ShearRun run_shear_one(const ShearSpec& spec, double target, dem::Simulation& sim, const ShearProgressFn& progress) {
  spec.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  ShearRun run;
  run.target = target;
  run.inertial_number = spec.inertial_number(target);
  const LabSoil& soil = spec.soil;
  LabSetup su = setup_lab(soil, sim, spec.bonds && soil.layer.soil_soil.bond.enabled);
  const double R = 0.5 * spec.box_diameter, h = spec.ring_height;
  const double hs = spec.specimen_height > 0 ? spec.specimen_height : 1.8 * h;
  const double area = std::numbers::pi * R * R;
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
  ProgressHook ph;
  if (progress) ph = [&](const std::string& st, double t, long long s) { progress({st, target, t, 0.0, s}); };
  std::unique_ptr<dem::BondModel> bonds;
  if (spec.bonds && soil.layer.soil_soil.bond.enabled) bonds = std::make_unique<dem::BondModel>(sim, soil.seed);
  sim.initialize();
  const double thr = soil.ke_threshold();
  SettleResult r1 = settle(sim, "fill", 1.2 * fall, thr, soil.max_stage_steps, soil.check_every, {}, ph);
  run.steps += r1.steps;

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
    st.wall_point[Platen] = Vec3(0, 0, ztop + 0.05 * soil.mean_diameter());
    st.wall_shift[Platen] = Vec3::Zero();
    sim.walls[Platen].point = st.wall_point[Platen];
    sim.restore(std::move(st));
  }
  install_lab_interactions(soil, su, sim, false);

  // servo: the platen's velocity from the last step's force
  const double vref = spec.servo_gain * soil.mean_diameter() / su.time_step.rayleigh;
  double sigma_now = 0;
  auto servo = [&](dem::Simulation& s) {
    sigma_now = s.wall_force(Platen).z() / area;
    const double e = (sigma_now - target) / target;
    const double v = std::clamp(vref * e, -spec.servo_max_speed, spec.servo_max_speed);
    s.walls[Platen].velocity = Vec3(0, 0, v);
  };

  // consolidation under the servo
  {
    double acc = 0;
    int n = 0;
    long long s = 0;
    const double t0 = sim.time;
    for (;;) {
      servo(sim);
      sim.step();
      ++s;
      acc += sim.wall_force(Platen).z() / area;
      ++n;
      if (s % soil.check_every == 0) {
        const double mean = acc / n;
        acc = 0;
        n = 0;
        if (progress) progress({"consolidate", target, sim.time, 0.0, s});
        if (!std::isfinite(mean)) throw LabError("lab shear: the platen force is not finite (unstable; reduce dt)");
        if (sim.time - t0 >= spec.consolidation_time && std::abs(mean / target - 1) < spec.consolidation_tolerance) break;
        if (s >= soil.max_stage_steps) {
          std::ostringstream os;
          os << "lab shear: the specimen did not consolidate to " << target / 1e3 << " kPa within " << s
             << " steps (mean normal stress " << mean / 1e3 << " kPa); raise servo_gain or max_stage_steps";
          throw LabError(os.str());
        }
      }
    }
    run.steps_consolidation = s;
    run.steps += s;
  }
  if (bonds) {
    run.bonds_formed = bonds->form_bonds();
    const double t0 = sim.time;
    while (sim.time - t0 < spec.relax_time) {
      servo(sim);
      sim.step();
      ++run.steps;
    }
  }
  run.specimen_height = sim.walls[Platen].point.z();

  // shear: lower ring and bottom plate along +x
  const double dmax_disp = spec.max_displacement > 0 ? spec.max_displacement : 0.1 * spec.box_diameter;
  const double dt = sim.params.dt;
  const long long nsteps = static_cast<long long>(std::ceil(dmax_disp / (spec.shear_speed * dt)));
  const int rec = spec.record_every > 0 ? spec.record_every
                                        : std::max(1, static_cast<int>(std::lround(1e-4 / (spec.shear_speed * dt))));
  sim.walls[Plate].velocity = Vec3(spec.shear_speed, 0, 0);
  sim.walls[Lower].velocity = Vec3(spec.shear_speed, 0, 0);
  const double x0 = sim.walls[Lower].base.x();
  double acc_s = 0, acc_t = 0;
  int acc_n = 0;
  double dev2 = 0, sig_sum = 0;
  for (long long s = 0; s < nsteps; ++s) {
    servo(sim);
    sim.step();
    const Vec3 fu = sim.wall_force(Upper), fp = sim.wall_force(Platen);
    acc_s += fp.z() / area;
    acc_t += (fu.x() + fp.x()) / area;
    ++acc_n;
    if (acc_n == rec || s + 1 == nsteps) {
      ShearSample q;
      q.displacement = sim.walls[Lower].base.x() - x0;
      q.sigma = acc_s / acc_n;
      q.tau = acc_t / acc_n;
      q.platen_z = sim.walls[Platen].point.z();
      if (!std::isfinite(q.sigma) || !std::isfinite(q.tau))
        throw LabError("lab shear: the wall forces are not finite during the shear (unstable; reduce dt)");
      run.samples.push_back(q);
      const double dev = q.sigma / target - 1;
      run.sigma_max_dev = std::max(run.sigma_max_dev, std::abs(dev));
      dev2 += dev * dev;
      sig_sum += q.sigma;
      if (q.tau > run.peak_tau || run.samples.size() == 1) {
        run.peak_tau = q.tau;
        run.peak_displacement = q.displacement;
      }
      acc_s = acc_t = 0;
      acc_n = 0;
      if (progress) progress({"shear", target, sim.time, q.displacement, s + 1});
    }
  }
  run.steps_shear = nsteps;
  run.steps += nsteps;
  const double m = static_cast<double>(run.samples.size());
  run.sigma_mean = sig_sum / m;
  run.sigma_rms_dev = std::sqrt(dev2 / m);
  const double dx = sim.walls[Lower].base.x();
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3& x = sim.particles.x[i];
    const bool lower = x.z() < h;
    const double rr = lower ? std::hypot(x.x() - dx, x.y()) : std::hypot(x.x(), x.y());
    if (rr > R || x.z() < 0) ++run.lost;
  }
  run.particles = sim.particles.size();
  if (bonds) run.bonds_broken = bonds->broken();
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // the bond model refers to sim; drop it while sim is alive
  bonds.reset();
  return run;
}

ShearReport run_shear(const ShearSpec& spec, const ShearProgressFn& progress,
                      const std::function<void(const dem::Simulation&, const ShearRun&)>& after_each) {
  spec.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  ShearReport rep;
  rep.box_diameters_mean = spec.box_diameter / spec.soil.mean_diameter();
  rep.box_diameters_max = spec.box_diameter / spec.soil.max_diameter();
  const double hs = spec.specimen_height > 0 ? spec.specimen_height : 1.8 * spec.ring_height;
  rep.height_diameters_max = hs / spec.soil.max_diameter();
  std::vector<double> sig, tau;
  for (double target : spec.normal_stress) {
    dem::Simulation sim;
    ShearRun r = run_shear_one(spec, target, sim, progress);
    rep.dt = sim.params.dt;
    rep.rayleigh = sim.time_step_report().rayleigh;
    if (after_each) after_each(sim, r);
    sig.push_back(r.sigma_mean);
    tau.push_back(r.peak_tau);
    rep.runs.push_back(std::move(r));
  }
  bool distinct = false;
  for (double s : spec.normal_stress) distinct = distinct || s != spec.normal_stress.front();
  if (rep.runs.size() >= 2 && distinct) {
    rep.mc = fit_mohr_coulomb(sig, tau);
    rep.has_mohr_coulomb = true;
  }
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace lab
