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
#include "lab/specimen.hpp"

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
  validate_box_specimen(box_specimen_of(*this), soil, "lab shear");
  auto bad = [](const std::string& f, const std::string& w) { throw std::invalid_argument("lab shear: " + f + " " + w); };
  const double hs = specimen_height > 0 ? specimen_height : 1.8 * ring_height;
  if (normal_stress.empty()) bad("normal_stress", "needs at least one value");
  for (double s : normal_stress)
    if (!(s > 0)) bad("normal_stress", "values must be > 0");
  if (!(shear_speed > 0)) bad("shear_speed", "must be > 0");
  if (!(max_displacement >= 0)) bad("max_displacement", "must be >= 0");
  if (!(max_inertial_number > 0)) bad("max_inertial_number", "must be > 0");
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
enum WallId { Plate = kPlate, Lower = kLowerRing, Upper = kUpperRing, Platen = kPlaten };
}

ShearRun run_shear_one(const ShearSpec& spec, double target, dem::Simulation& sim, const ShearProgressFn& progress) {
  spec.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  ShearRun run;
  run.target = target;
  run.inertial_number = spec.inertial_number(target);
  ProgressHook ph;
  if (progress) ph = [&](const std::string& st, double t, long long s) { progress({st, target, t, 0.0, s}); };
  BoxSpecimen sp = prepare_box_specimen(spec.soil, box_specimen_of(spec), target, sim, "lab shear", ph);
  const double R = sp.radius, h = sp.ring_height, area = sp.area;
  std::unique_ptr<dem::BondModel>& bonds = sp.bonds;
  run.bonds_formed = sp.bonds_formed;
  run.steps = sp.steps;
  run.steps_consolidation = sp.steps_consolidation;
  auto servo = [&](dem::Simulation& s) { sp.servo(s); };
  run.specimen_height = sp.platen_z;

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
