#include "lab/tension.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "lab/aor.hpp"   // check_size
#include "lab/grip.hpp"

namespace lab {

using dem::Vec3;

namespace {
// Takes the flagged walls and their contacts out of an initialised simulation (the others keep
// their order and history).
void remove_walls(dem::Simulation& sim, const std::vector<int>& drop) {
  dem::Simulation::State st = sim.capture();
  std::vector<long long> new_index(sim.walls.size(), -1);
  std::vector<dem::Wall> walls;
  std::vector<Vec3> point, base, shift;
  for (std::size_t k = 0; k < sim.walls.size(); ++k) {
    if (k < drop.size() && drop[k]) continue;
    new_index[k] = static_cast<long long>(walls.size());
    walls.push_back(sim.walls[k]);
    point.push_back(st.wall_point[k]);
    base.push_back(st.wall_base[k]);
    shift.push_back(st.wall_shift[k]);
  }
  // wall contacts of the walls that go are dropped; the others follow their wall's new index
  st.contacts.keep_if([&](const dem::SavedContacts::Ids& c) {
    return c.b >= 0 || new_index[static_cast<std::size_t>(-1 - c.b)] >= 0;
  });
  for (auto& c : st.contacts.ids)
    if (c.b < 0) c.b = -1 - new_index[static_cast<std::size_t>(-1 - c.b)];
  sim.walls = std::move(walls);
  st.wall_point = std::move(point);
  st.wall_base = std::move(base);
  st.wall_shift = std::move(shift);
  sim.restore(std::move(st));
}
}  // namespace

double TensionSpec::inertial_number() const {
  const double eps_dot = pull_speed / gauge_length();
  return eps_dot * soil.mean_diameter() * std::sqrt(soil.layer.soil.density / consolidation_stress);
}

void TensionSpec::validate() const {
  soil.validate();
  validate_box_specimen(box_specimen_of(*this), soil, "lab tension");
  auto bad = [](const std::string& f, const std::string& w) { throw std::invalid_argument("lab tension: " + f + " " + w); };
  const double hs = height();
  if (!(consolidation_stress > 0)) bad("consolidation_stress", "must be > 0");
  if (!(grip_thickness >= 0)) bad("grip_thickness", "must be >= 0");
  if (!(pull_speed > 0)) bad("pull_speed", "must be > 0");
  if (!(ramp_time >= 0)) bad("ramp_time", "must be >= 0");
  if (!(max_strain > 0 && max_strain <= 1)) bad("max_strain", "must be in (0, 1]");
  if (!(stop_fraction >= 0 && stop_fraction < 1)) bad("stop_fraction", "must be in [0, 1)");
  if (!(max_inertial_number > 0)) bad("max_inertial_number", "must be > 0");
  if (!(release_time >= 0)) bad("release_time", "must be >= 0");
  if (record_every < 0) bad("record_every", "must be >= 0");
  check_size("box_diameter", box_diameter, soil.max_diameter(), min_diameters);
  check_size("specimen_height", hs, soil.max_diameter(), min_height_diameters);
  if (!(gauge_length() >= min_gauge_diameters * soil.max_diameter())) {
    char b[300];
    std::snprintf(b, sizeof b,
                  "lab tension: grip_thickness = %.4g m leaves a gauge length of %.4g m between the grips (specimen_height - "
                  "2 grip_thickness), less than min_gauge_diameters = %.3g d_max = %.4g m",
                  grip(), gauge_length(), min_gauge_diameters, min_gauge_diameters * soil.max_diameter());
    throw LabError(b);
  }
  const double I = inertial_number();
  if (I > max_inertial_number) {
    char b[400];
    std::snprintf(b, sizeof b,
                  "lab tension: pull_speed = %.4g m/s is not quasi-static: inertial number I = eps_dot d sqrt(rho / "
                  "sigma_c) = %.3g at consolidation_stress = %.4g kPa exceeds max_inertial_number = %.3g (eps_dot = v / "
                  "%.4g m, the gauge length); the largest admissible speed is %.3g m/s",
                  pull_speed, I, consolidation_stress / 1e3, max_inertial_number, gauge_length(),
                  pull_speed * max_inertial_number / I);
    throw LabError(b);
  }
}

StrengthBound strength_bound(const dem::Simulation& sim, const dem::BondModel& bonds, double z0, double z1, double slice,
                             double area) {
  const auto& P = sim.particles;
  StrengthBound out;
  out.bound = out.ideal = std::numeric_limits<double>::infinity();
  const double dz = 0.25 * slice;
  for (double z = z0 + 0.5 * dz; z < z1; z += dz) {
    double fb = 0, fi = 0;
    for (const dem::Bond& b : bonds.bonds()) {
      if (b.status != dem::BondStatus::Active) continue;
      const Vec3 &xa = P.x[b.ia], &xb = P.x[b.ib];
      if ((xa.z() - z) * (xb.z() - z) >= 0) continue;
      const Vec3 d = xa - xb;
      const double dist = d.norm();
      const double c = std::abs(d.z()) / dist, s = std::sqrt(std::max(0.0, 1 - c * c));
      const double A = b.coeffs.area();
      double cap = b.coeffs.sigma_max * A;
      if (b.coeffs.max_distance > 0) {   // it goes at the separation: its tension then
        const double tension_now = -b.state.Fn.dot(b.state.axis);
        cap = std::min(cap, std::max(0.0, tension_now + b.coeffs.Sn * A * (b.coeffs.max_distance - dist)));
      }
      fi += cap * c;
      fb += cap * c + b.coeffs.tau_max * A * s;
    }
    if (fb < out.bound) {
      out.bound = fb;
      out.bound_height = z;
    }
    if (fi < out.ideal) {
      out.ideal = fi;
      out.ideal_height = z;
    }
  }
  out.bound = std::isfinite(out.bound) ? out.bound / area : 0.0;
  out.ideal = std::isfinite(out.ideal) ? out.ideal / area : 0.0;
  return out;
}

void pull_apart(dem::Simulation& sim, dem::BondModel* bonds, const PullSpec& spec, TensionRun& run,
                const TensionProgressFn& progress) {
  if (!sim.initialized()) sim.initialize();
  auto& P = sim.particles;
  if (P.size() == 0) throw LabError(spec.test + ": no particles to pull");
  double bottom = std::numeric_limits<double>::infinity(), top = -bottom, rmax = 0, dmean = 0, rxy = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    bottom = std::min(bottom, P.x[i].z() - P.radius[i]);
    top = std::max(top, P.x[i].z() + P.radius[i]);
    rmax = std::max(rmax, P.radius[i]);
    dmean += 2 * P.radius[i] / static_cast<double>(P.size());
    rxy = std::max(rxy, std::hypot(P.x[i].x(), P.x[i].y()));
  }
  const double t = spec.grip_thickness;
  std::vector<dem::Id> lo, hi;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (P.x[i].z() < bottom + t) lo.push_back(P.id[i]);
    else if (P.x[i].z() > top - t) hi.push_back(P.id[i]);
  }
  if (lo.empty() || hi.empty() || !(top - bottom > 2 * t))
  {
    char b[400];
    std::snprintf(b, sizeof b,
                  "%s: the specimen is %.4g m high where it is to be gripped: grip_thickness = %.4g m at each end leaves no "
                  "grip or no gauge length (a specimen that did not stand without its mould, unbonded and cohesionless, "
                  "has no tensile strength to measure)",
                  spec.test.c_str(), top - bottom, t);
    throw LabError(b);
  }
  const std::size_t broken0 = bonds ? bonds->broken() : 0;
  std::size_t separated1 = 0;
  auto grips = ParticleGrips::attach(sim);
  const int gb = grips->add(lo, Vec3::Zero()), gt = grips->add(hi, Vec3::Zero());
  run.grip_bottom = lo.size();
  run.grip_top = hi.size();
  run.area = spec.area;
  const double dt = sim.params.dt;
  auto tension = [&](double& top_t, double& bot_t) {
    top_t = -grips->load(gt).z();
    bot_t = grips->load(gb).z();
    return 0.5 * (top_t + bot_t);
  };

  // grips held for hold_time
  {
    long long s = 0;
    const double t0 = sim.time;
    while (sim.time - t0 < spec.hold_time) {
      sim.step();
      ++s;
      if (progress && s % 1000 == 0) progress({"hold", sim.time, 0.0, s});
    }
    run.steps_release += s;
    run.steps += s;
  }
  run.bonds_broken_release += bonds ? bonds->broken() - broken0 : 0;
  const std::size_t broken1 = bonds ? bonds->broken() : 0;
  separated1 = bonds ? bonds->broken_by_separation() : 0;

  // the specimen at the start of the pull: grips' inner faces, heights by id for the failure plane
  double zlo = -std::numeric_limits<double>::infinity(), zhi = -zlo;
  bottom = std::numeric_limits<double>::infinity();
  top = -bottom;
  for (std::size_t i = 0; i < P.size(); ++i) {
    bottom = std::min(bottom, P.x[i].z() - P.radius[i]);
    top = std::max(top, P.x[i].z() + P.radius[i]);
  }
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!grips->gripped(i)) continue;
    if (P.x[i].z() < 0.5 * (bottom + top)) zlo = std::max(zlo, P.x[i].z() + P.radius[i]);
    else zhi = std::min(zhi, P.x[i].z() - P.radius[i]);
  }
  run.bottom = bottom;
  run.top = top;
  run.gauge_length = zhi - zlo;
  if (!(run.gauge_length > 0)) run.gauge_length = top - bottom - 2 * t;
  std::vector<std::pair<dem::Id, double>> z_of;
  z_of.reserve(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) z_of.emplace_back(P.id[i], P.x[i].z());
  std::sort(z_of.begin(), z_of.end());
  auto z_at_start = [&](dem::Id id) {
    return std::lower_bound(z_of.begin(), z_of.end(), std::pair<dem::Id, double>{id, -1e300})->second;
  };
  run.slice = spec.slice > 0 ? spec.slice : dmean;
  if (bonds) run.bound = strength_bound(sim, *bonds, bottom + t, top - t, run.slice, spec.area);
  {
    double a, b;
    sim.step();   // one held step so that the loads are of the present state
    ++run.steps_release;
    ++run.steps;
    run.start_force = tension(a, b);
  }

  // pull
  const double L0 = run.gauge_length;
  const double max_sep = spec.max_strain * L0;
  const long long nominal = static_cast<long long>(std::ceil(max_sep / (spec.pull_speed * dt) + spec.ramp_time / (2 * dt)));
  const int rec = spec.record_every > 0 ? spec.record_every : static_cast<int>(std::max<long long>(1, nominal / 500));
  const double t_pull = sim.time;
  double sep = 0, acc_f = 0, acc_t = 0, acc_b = 0;
  int acc_n = 0;
  long long s = 0;
  const std::size_t max_steps = static_cast<std::size_t>(nominal) + 10;
  for (;;) {
    const double tp = sim.time - t_pull + dt;   // the time at the end of this step
    const double ramp = spec.ramp_time > 0 ? std::min(1.0, tp / spec.ramp_time) : 1.0;
    const double v = spec.pull_speed * ramp;
    grips->set_velocity(gb, Vec3(0, 0, -0.5 * v));
    grips->set_velocity(gt, Vec3(0, 0, 0.5 * v));
    sim.step();
    ++s;
    sep += v * dt;
    double ft, fb;
    acc_f += tension(ft, fb);
    acc_t += ft;
    acc_b += fb;
    ++acc_n;
    const bool end = sep >= max_sep || static_cast<std::size_t>(s) >= max_steps;
    if (acc_n == rec || end) {
      TensionSample q;
      q.separation = sep;
      q.strain = sep / L0;
      q.force = acc_f / acc_n;
      q.force_top = acc_t / acc_n;
      q.force_bottom = acc_b / acc_n;
      q.stress = q.force / spec.area;
      q.bonds_broken = bonds ? bonds->broken() - broken1 : 0;
      if (!std::isfinite(q.force)) throw LabError(spec.test + ": the grip forces are not finite during the pull (unstable; reduce dt)");
      run.samples.push_back(q);
      if (q.force > run.peak_force || run.samples.size() == 1) {
        run.peak_force = q.force;
        run.peak_stress = q.stress;
        run.peak_strain = q.strain;
        run.peak_separation = q.separation;
      }
      acc_f = acc_t = acc_b = 0;
      acc_n = 0;
      if (progress) progress({"pull", sim.time, q.strain, s});
      if (spec.stop_fraction > 0 && run.peak_force > 0 && q.force < spec.stop_fraction * run.peak_force &&
          q.strain > 2 * run.peak_strain) {
        run.stopped_after_peak = true;
        break;
      }
    }
    if (end) break;
  }
  run.steps_pull = s;
  run.steps += s;

  // failure plane: the slice with the most bonds broken during the pull
  const double slice = run.slice;
  const std::size_t nslices = static_cast<std::size_t>(std::ceil((top - bottom) / slice));
  run.broken_by_slice.assign(std::max<std::size_t>(1, nslices), 0);
  run.failure_height = std::numeric_limits<double>::quiet_NaN();
  if (bonds) {
    for (const dem::Bond& b : bonds->bonds()) {
      if (b.status != dem::BondStatus::Broken || b.broken_time < t_pull) continue;
      const double zm = 0.5 * (z_at_start(b.a) + z_at_start(b.b));
      const auto k = static_cast<std::size_t>(std::clamp((zm - bottom) / slice, 0.0, static_cast<double>(run.broken_by_slice.size() - 1)));
      ++run.broken_by_slice[k];
    }
    run.bonds_broken_pull = bonds->broken() - broken1;
    run.bonds_separated_pull = bonds->broken_by_separation() - separated1;
    const auto it = std::max_element(run.broken_by_slice.begin(), run.broken_by_slice.end());
    if (*it > 0) {
      run.bonds_crossing_failure = *it;
      run.failure_height = bottom + slice * (static_cast<double>(it - run.broken_by_slice.begin()) + 0.5);
      run.failure_height_fraction = (run.failure_height - bottom) / (top - bottom);
    }
  }

  // lost: centres outside the specimen's envelope (its radius + d_max; its ends moved with the grips + d_max)
  const double half = 0.5 * sep;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec3& x = P.x[i];
    if (std::hypot(x.x(), x.y()) > rxy + 2 * rmax || x.z() < bottom - half - 2 * rmax || x.z() > top + half + 2 * rmax) ++run.lost;
  }
  run.particles = P.size();
}

TensionRun run_tension(const TensionSpec& spec, dem::Simulation& sim, const TensionProgressFn& progress) {
  spec.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  TensionRun run;
  run.consolidation_stress = spec.consolidation_stress;
  run.inertial_number = spec.inertial_number();
  ProgressHook ph;
  if (progress) ph = [&](const std::string& st, double t, long long s) { progress({st, t, 0.0, s}); };
  BoxSpecimen sp = prepare_box_specimen(spec.soil, box_specimen_of(spec), spec.consolidation_stress, sim, "lab tension", ph);
  run.bonds_formed = sp.bonds_formed;
  run.steps = sp.steps;
  run.steps_consolidation = sp.steps_consolidation;
  run.specimen_height = sp.platen_z;

  // the mould away: platen and rings out, the specimen springs back on the bottom plate (free
  // upwards and laterally), settles; then the plate out too
  const std::size_t broken0 = sp.bonds ? sp.bonds->broken() : 0;
  remove_walls(sim, {0, 1, 1, 1});
  {
    const SettleResult rs = settle(sim, "release", spec.release_time, spec.soil.ke_threshold(), spec.soil.max_stage_steps,
                                   spec.soil.check_every, {}, ph);
    run.steps_release = rs.steps;
    run.steps += rs.steps;
  }
  // the plate out and gravity off: the specimen floats free for release_time, shedding the
  // compression its own weight left in it, before it is gripped
  remove_walls(sim, {1});
  sim.params.gravity = Vec3::Zero();
  {
    const double t0 = sim.time;
    while (sim.time - t0 < spec.release_time) {
      sim.step();
      ++run.steps_release;
      ++run.steps;
    }
  }
  run.bonds_broken_release = sp.bonds ? sp.bonds->broken() - broken0 : 0;
  PullSpec ps;
  ps.area = sp.area;
  ps.grip_thickness = spec.grip();
  ps.pull_speed = spec.pull_speed;
  ps.ramp_time = spec.ramp_time;
  ps.max_strain = spec.max_strain;
  ps.stop_fraction = spec.stop_fraction;
  ps.hold_time = 0;
  ps.slice = spec.soil.mean_diameter();
  ps.record_every = spec.record_every;
  pull_apart(sim, sp.bonds.get(), ps, run, progress);
  if (sp.bonds) run.bonds_broken = sp.bonds->broken();
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sp.bonds.reset();   // the bond model refers to sim; drop it while sim is alive
  return run;
}

}  // namespace lab
