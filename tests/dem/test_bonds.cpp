// Bonding V2 (dem/terms/bond_v2.hpp, dem/bonds.hpp) against closed-form results.
//
// Set-up of the two-body tests: equal spheres r = 1 mm, density 2500 kg/m^3, E = 1e7 Pa, nu = 0.3,
// frictionless base law with e = 1, no gravity; centres 2r x 1.01 apart (a gap of 0.02 r, so the
// Hertz base law never engages), bonds formed with contact_radius_factor 1.02. R_b = r,
// A = pi r^2, J = pi r^4 / 2. Particle ids 1 (at -x) and 2 (at +x); the bond's "i" is id 1, its
// axis n = (x_1 - x_2)/|.| = -x.
//
// Kinematic drive ("drive"): after each step the driven velocities are reset and the forces that
// the next first half kick would use are zeroed, so the particles move exactly as prescribed and
// the bond sees a known relative displacement; the force the bond produced is read from
// particles.f / particles.t before the reset.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>

#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "fixtures.hpp"

using namespace dem;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double r0 = 1e-3, rho = 2500;
const double L0 = 2 * r0 * 1.01;   // centre distance of the bonded pair
const double A0 = kPi * r0 * r0, J0 = kPi * r0 * r0 * r0 * r0 / 2;
const double m0 = rho * 4.0 / 3.0 * kPi * r0 * r0 * r0;

BondParams bond_params(double Sn = 1e10, double St = 5e9, double sig = 1e9, double tau = 1e9) {
  BondParams b;
  b.enabled = true;
  b.normal_stiffness = Sn;
  b.shear_stiffness = St;
  b.normal_strength = sig;
  b.shear_strength = tau;
  b.disk_scale = 1.0;
  b.contact_radius_factor = 1.02;
  return b;
}

void bonded_pair(Simulation& s, const BondParams& b, double dt) {
  const int a = fixtures::add_mat(s, "a");
  auto p = fixtures::frictionless(1.0);
  p.bond = b;
  s.materials.set_interaction(a, a, p);
  s.particles.add(1, r0, rho, a, Vec3(-L0 / 2, 0, 0));
  s.particles.add(2, r0, rho, a, Vec3(L0 / 2, 0, 0));
  s.params.gravity.setZero();
  s.params.dt = dt;
}

Index idx(const Simulation& s, Id id) {
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.id[i] == id) return static_cast<Index>(i);
  FAIL("no particle id " << id);
  return -1;
}

// Prescribes v, w of the listed ids for the next step and clears their pending forces.
struct Drive {
  std::vector<std::tuple<Id, Vec3, Vec3>> set;   // id, v, w
  void apply(Simulation& s) const {
    for (const auto& [id, v, w] : set) {
      const Index i = idx(s, id);
      s.particles.v[i] = v;
      s.particles.w[i] = w;
      s.particles.f[i].setZero();
      s.particles.t[i].setZero();
    }
  }
};

void run_driven(Simulation& s, const Drive& d, long long steps) {
  d.apply(s);
  for (long long k = 0; k < steps; ++k) {
    s.step();
    if (k + 1 < steps) d.apply(s);
  }
}
}  // namespace

TEST_CASE("bonds: axial oscillation has the period 2 pi sqrt(m*/(S_n A))", "[bonds]") {
  Simulation s;
  const BondParams bp = bond_params();
  const double kn = bp.normal_stiffness * A0, ms = m0 / 2;
  const double T = 2 * kPi * std::sqrt(ms / kn);
  bonded_pair(s, bp, T / 1000);
  const double v0 = 1e-3;   // amplitude v0/omega = 1.3e-8 m << gap 2e-5 m
  s.particles.v[0] = Vec3(-v0 / 2, 0, 0);
  s.particles.v[1] = Vec3(v0 / 2, 0, 0);
  BondModel bm(s, 1);
  REQUIRE(bm.form_bonds() == 1);
  s.initialize();
  std::vector<double> downs;   // times where the separation speed crosses zero downwards
  double prev = v0;
  for (int k = 0; k < 10500; ++k) {
    s.step();
    const double vrel = s.particles.v[idx(s, 2)].x() - s.particles.v[idx(s, 1)].x();
    if (prev > 0 && vrel <= 0) downs.push_back(s.time - s.params.dt * vrel / (vrel - prev));
    prev = vrel;
  }
  REQUIRE(downs.size() >= 10);
  REQUIRE(s.contact_count() == 0);   // the base law stayed out of it
  const double Tm = (downs.back() - downs.front()) / static_cast<double>(downs.size() - 1);
  INFO("period measured " << Tm << " s, closed form " << T << " s, rel. error " << (Tm - T) / T);
  REQUIRE_THAT(Tm, WithinRel(T, 0.01));
}

TEST_CASE("bonds: static axial, shear, torsion and bending stiffness", "[bonds]") {
  const BondParams bp = bond_params();
  const double dt = 1e-7;
  const long long K = 2000;
  SECTION("axial: F = S_n A x separation") {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    const double V = 1e-3;   // separation 2e-7 m
    run_driven(s, Drive{{{1, Vec3(-V / 2, 0, 0), Vec3::Zero()}, {2, Vec3(V / 2, 0, 0), Vec3::Zero()}}}, K);
    const double sep = (s.particles.x[idx(s, 2)] - s.particles.x[idx(s, 1)]).norm() - L0;
    const double F = bp.normal_stiffness * A0 * sep;
    INFO("axial force " << -s.particles.f[idx(s, 2)].x() << " N, closed form " << F);
    REQUIRE_THAT(sep, WithinRel(V * K * dt, 1e-6));
    REQUIRE_THAT(-s.particles.f[idx(s, 2)].x(), WithinRel(F, 0.01));
    REQUIRE_THAT(s.particles.f[idx(s, 1)].x(), WithinRel(F, 0.01));
    REQUIRE(bm.stresses()[0].sigma == Approx(F / A0).epsilon(0.01));
  }
  SECTION("shear: F = S_t A x tangential displacement") {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    const double V = 1e-3;
    run_driven(s, Drive{{{1, Vec3::Zero(), Vec3::Zero()}, {2, Vec3(0, V, 0), Vec3::Zero()}}}, K);
    const double u = V * K * dt;
    const double F = bp.shear_stiffness * A0 * u;
    const Vec3 f2 = s.particles.f[idx(s, 2)];
    INFO("shear force " << -f2.y() << " N, closed form " << F);
    REQUIRE_THAT(-f2.y(), WithinRel(F, 0.01));
    // the lever arm: -F y on sphere 2 at its bond point x_2 - l x, +F y on sphere 1 at x_1 + l x
    // (l = L0/2): both get the torque +F l z, together balancing the couple F L0 of the pair
    REQUIRE_THAT(s.particles.t[idx(s, 2)].z(), WithinRel(F * L0 / 2, 0.01));
    REQUIRE_THAT(s.particles.t[idx(s, 1)].z(), WithinRel(F * L0 / 2, 0.01));
  }
  SECTION("torsion: M = S_t J x twist angle") {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    const double W = 1.0;   // rad/s, twist 2e-4 rad
    run_driven(s, Drive{{{1, Vec3::Zero(), Vec3::Zero()}, {2, Vec3::Zero(), Vec3(W, 0, 0)}}}, K);
    const double M = bp.shear_stiffness * J0 * W * K * dt;
    INFO("twisting moment " << -s.particles.t[idx(s, 2)].x() << " N m, closed form " << M);
    REQUIRE_THAT(-s.particles.t[idx(s, 2)].x(), WithinRel(M, 0.01));
    REQUIRE_THAT(s.particles.t[idx(s, 1)].x(), WithinRel(M, 0.01));
    REQUIRE(s.particles.f[idx(s, 2)].norm() < 1e-12 * M / r0);
  }
  SECTION("bending: M = S_n J/2 x relative rotation (plus the shear lever arm)") {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    const double W = 1.0;
    run_driven(s, Drive{{{1, Vec3::Zero(), Vec3::Zero()}, {2, Vec3::Zero(), Vec3(0, 0, W)}}}, K);
    const double th = W * K * dt, l = L0 / 2;
    const double Mb = bp.normal_stiffness * J0 / 2 * th;
    const Vec3 Mt = bm.bonds()[0].state.Mt;   // on id 1
    INFO("bending moment " << Mt.z() << " N m, closed form " << Mb);
    REQUIRE_THAT(Mt.z(), WithinRel(Mb, 0.01));
    // rotating sphere 2 moves its bond point by -l th y: shear force +S_t A l th y on it
    const double Fs = bp.shear_stiffness * A0 * l * th;
    REQUIRE_THAT(s.particles.f[idx(s, 2)].y(), WithinRel(Fs, 0.01));
    REQUIRE_THAT(-s.particles.t[idx(s, 2)].z(), WithinRel(Mb + Fs * l, 0.01));
  }
}

namespace {
// Pulls (shear = false: along the axis; true: across it) until the bond breaks. Returns the
// displacement at break and the stress of the last intact step.
struct BreakResult {
  double disp = 0, stress_last = 0, stress_break = 0, force_last = 0;
  std::size_t broken = 0;
  BondStatus status = BondStatus::Active;
};
BreakResult pull_to_break(const BondParams& bp, bool shear, Simulation& s, BondModel& bm) {
  const double dt = 1e-7;
  bonded_pair(s, bp, dt);
  bm.form_bonds();
  s.initialize();
  const double target = shear ? bp.shear_strength / bp.shear_stiffness : bp.normal_strength / bp.normal_stiffness;
  const double V = target / (4000 * dt);   // ~4000 steps to break: increments of 0.025 %
  Drive d{{{1, Vec3::Zero(), Vec3::Zero()}, {2, shear ? Vec3(0, V, 0) : Vec3(V, 0, 0), Vec3::Zero()}}};
  BreakResult out;
  d.apply(s);
  for (int k = 0; k < 10000; ++k) {
    const double before = bm.bonds()[0].sigma, tau_before = bm.bonds()[0].tau;
    s.step();
    if (bm.bonds()[0].status != BondStatus::Active) {
      out.disp = V * (k + 1) * dt;
      out.stress_last = shear ? tau_before : before;
      out.stress_break = shear ? bm.bonds()[0].tau : bm.bonds()[0].sigma;
      out.broken = bm.broken();
      out.status = bm.bonds()[0].status;
      // after the break only the base law (out of contact here) remains
      REQUIRE(s.particles.f[idx(s, 2)].norm() == 0.0);
      return out;
    }
    out.force_last = shear ? std::abs(s.particles.f[idx(s, 2)].y()) : std::abs(s.particles.f[idx(s, 2)].x());
    d.apply(s);
  }
  FAIL("bond did not break");
  return out;
}
}  // namespace

TEST_CASE("bonds: tensile break at sigma_max, shear break at tau_max", "[bonds]") {
  SECTION("tension") {
    const BondParams bp = bond_params(1e10, 5e9, 1e5, 1e9);
    Simulation s;
    BondModel bm(s, 1);
    const auto r = pull_to_break(bp, false, s, bm);
    const double force_sigma = r.force_last / A0;   // force-based prediction |Fn|/A
    INFO("sigma at break " << r.stress_last << " Pa (|Fn|/A " << force_sigma << "), sigma_max " << bp.normal_strength
                           << ", separation " << r.disp << " m vs sigma_max/S_n " << bp.normal_strength / bp.normal_stiffness);
    REQUIRE_THAT(r.stress_last, WithinRel(bp.normal_strength, 0.01));
    REQUIRE(r.stress_last <= bp.normal_strength);
    REQUIRE(r.stress_break > bp.normal_strength);
    REQUIRE_THAT(force_sigma, WithinRel(bp.normal_strength, 0.01));
    REQUIRE_THAT(r.disp, WithinRel(bp.normal_strength / bp.normal_stiffness, 0.01));
    REQUIRE(r.broken == 1);
    REQUIRE(bm.active() == 0);
    REQUIRE(bm.broken_by_layer_pair().at({-1, -1}) == 1);
    REQUIRE(bm.damage()[0] == 1.0);
  }
  SECTION("shear") {
    const BondParams bp = bond_params(1e10, 5e9, 1e9, 1e5);
    Simulation s;
    BondModel bm(s, 1);
    const auto r = pull_to_break(bp, true, s, bm);
    const double force_tau = r.force_last / A0;
    INFO("tau at break " << r.stress_last << " Pa (|Ft|/A " << force_tau << "), tau_max " << bp.shear_strength
                         << ", displacement " << r.disp << " m vs tau_max/S_t " << bp.shear_strength / bp.shear_stiffness);
    REQUIRE_THAT(r.stress_last, WithinRel(bp.shear_strength, 0.01));
    REQUIRE(r.stress_break > bp.shear_strength);
    REQUIRE_THAT(force_tau, WithinRel(bp.shear_strength, 0.01));
    REQUIRE_THAT(r.disp, WithinRel(bp.shear_strength / bp.shear_stiffness, 0.01));
    REQUIRE(r.broken == 1);
  }
  SECTION("compression does not count toward sigma") {
    const BondParams bp = bond_params(1e10, 5e9, 1e5, 1e9);
    Simulation s;
    bonded_pair(s, bp, 1e-7);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    // push together by 1.5 x the tensile break displacement (still inside the gap)
    const double V = 1.5 * bp.normal_strength / bp.normal_stiffness / (2000 * 1e-7);
    run_driven(s, Drive{{{1, Vec3::Zero(), Vec3::Zero()}, {2, Vec3(-V, 0, 0), Vec3::Zero()}}}, 2000);
    REQUIRE(bm.broken() == 0);
    REQUIRE(bm.bonds()[0].sigma == 0.0);
    REQUIRE_THAT(s.particles.f[idx(s, 2)].x(), WithinRel(1.5 * bp.normal_strength * A0, 0.01));
  }
}

TEST_CASE("bonds: EDEM's contact rule breaks a bond once the contact spheres part", "[bonds]") {
  // strengths far beyond reach: only the separation rule can break the bond. Contact spheres of
  // 1.02 r: the bond must break at the first step whose centre distance exceeds 2 r x 1.02, i.e.
  // after a stretch of 2 r (1.02 - 1.01) = 2e-5 m from L0.
  const double dt = 1e-7, V = 0.02;   // m/s: 2e-9 m per step, 1e-4 of the stretch
  const double limit = 2 * r0 * 1.02;
  for (bool rule : {true, false}) {
    BondParams bp = bond_params(1e10, 5e9, 1e15, 1e15);
    bp.break_on_separation = rule;
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    s.initialize();
    REQUIRE_THAT(bm.bonds()[0].coeffs.max_distance, WithinRel(rule ? limit : 0.0, 1e-15));
    Drive d{{{1, Vec3::Zero(), Vec3::Zero()}, {2, Vec3(V, 0, 0), Vec3::Zero()}}};
    d.apply(s);
    double dist_at_break = -1, dist_before = -1;
    for (int k = 0; k < 15000 && dist_at_break < 0; ++k) {
      dist_before = (s.particles.x[idx(s, 2)] - s.particles.x[idx(s, 1)]).norm();
      s.step();
      if (bm.bonds()[0].status != BondStatus::Active) {
        dist_at_break = (s.particles.x[idx(s, 2)] - s.particles.x[idx(s, 1)]).norm();
        break;
      }
      d.apply(s);
    }
    if (rule) {
      INFO("distance at break " << dist_at_break << " m, limit " << limit << " m");
      REQUIRE(dist_at_break > 0);
      // the bond is evaluated at the positions of the step that crossed the limit
      REQUIRE(dist_before <= limit + V * dt);
      REQUIRE(dist_at_break > limit - V * dt);
      REQUIRE(dist_at_break <= limit + 2 * V * dt);
      REQUIRE(bm.broken() == 1);
      REQUIRE(bm.broken_by_separation() == 1);
      REQUIRE(bm.bonds()[0].separated);
      REQUIRE(bm.bonds()[0].sigma < 1e15);   // not by stress
      // the state keeps the flag through a save / load
      Simulation s2;
      bonded_pair(s2, bp, dt);
      BondModel bm2(s2, 1);
      bm2.deserialize(bm.serialize());
      REQUIRE(bm2.broken_by_separation() == 1);
      REQUIRE(bm2.bonds()[0].separated);
      REQUIRE(bm2.bonds()[0].coeffs.max_distance == bm.bonds()[0].coeffs.max_distance);
    } else {
      REQUIRE(dist_at_break < 0);   // 15000 steps = 3e-5 m of stretch, past the limit: still bonded
      REQUIRE(bm.active() == 1);
      REQUIRE(bm.broken_by_separation() == 0);
    }
  }
}

namespace {
// Sets the pair to the exact rigid motion at time t (rotation Omega about the centre c0 + V t,
// applied to the reference positions p1, p2) and evaluates the bond alone.
void rigid_state(Simulation& s, const Vec3& omega, const Vec3& V, const Vec3& c0, const Vec3& p1, const Vec3& p2,
                 double t) {
  const double ang = omega.norm() * t;
  const Mat3 R = omega.norm() > 0 ? Mat3(Eigen::AngleAxisd(ang, omega.normalized())) : Mat3::Identity();
  const Vec3 c = c0 + V * t;
  const Vec3 q[2] = {p1, p2};
  for (Id id : {1, 2}) {
    const Index i = idx(s, id);
    const Vec3 rel = R * (q[id - 1] - c0);
    s.particles.x[i] = c + rel;
    s.particles.v[i] = V + omega.cross(rel);
    s.particles.w[i] = omega;
    s.particles.f[i].setZero();
    s.particles.t[i].setZero();
  }
}
}  // namespace

TEST_CASE("bonds: a rigidly moving bonded pair stays force-free", "[bonds]") {
  const BondParams bp = bond_params(1e10, 5e9, 1e5, 1e5);
  const double Fbreak = bp.normal_strength * A0, Mbreak = bp.normal_strength * J0 / (2 * r0);
  const double dt = 1e-6;
  struct Case {
    const char* name;
    Vec3 omega, V;
  };
  for (const Case& c : {Case{"about an axis perpendicular to the bond", Vec3(0, 0, 200), Vec3::Zero()},
                        Case{"about the bond axis", Vec3(300, 0, 0), Vec3::Zero()},
                        Case{"about an oblique axis, translating", Vec3(50, -120, 80), Vec3(0.3, -0.2, 0.1)}}) {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    const Vec3 p1 = s.particles.x[idx(s, 1)], p2 = s.particles.x[idx(s, 2)];
    double fmax = 0, mmax = 0;
    const int steps = 20000;   // 4 rad about z, 6 rad about x
    for (int k = 1; k <= steps; ++k) {
      s.time = k * dt;
      rigid_state(s, c.omega, c.V, Vec3::Zero(), p1, p2, k * dt);
      bm.add_forces();
      const auto& b = bm.bonds()[0].state;
      fmax = std::max({fmax, b.Fn.norm(), b.Ft.norm(), s.particles.f[0].norm(), s.particles.f[1].norm()});
      mmax = std::max({mmax, b.Mn.norm(), b.Mt.norm()});
    }
    INFO(c.name << ": largest bond force " << fmax << " N (" << fmax / Fbreak << " of the break force), moment "
                << mmax / Mbreak << " of the break moment");
    REQUIRE(fmax < 1e-9 * Fbreak);
    REQUIRE(mmax < 1e-9 * Mbreak);
  }
}

TEST_CASE("bonds: stored forces and moments turn with a rigidly rotating pair", "[bonds]") {
  const BondParams bp = bond_params();
  const double dt = 1e-6;
  for (const bool axial : {false, true}) {
    Simulation s;
    bonded_pair(s, bp, dt);
    BondModel bm(s, 1);
    bm.form_bonds();
    // pre-load: shear along y, bending about z and y, twist, tension (hand-driven, 20 steps)
    for (int k = 0; k < 20; ++k) {
      const Index i2 = idx(s, 2);
      s.particles.v[i2] = Vec3(1e-3, 2e-3, 0);   // the axis stays in the x-y plane
      s.particles.w[i2] = Vec3(0.5, 1.0, 2.0);
      s.particles.x[i2] += dt * s.particles.v[i2];
      bm.add_forces();
    }
    const terms::BondState pre = bm.bonds()[0].state;
    REQUIRE(pre.Ft.norm() > 0);
    REQUIRE(pre.Mt.norm() > 0);
    const Vec3 p1 = s.particles.x[idx(s, 1)], p2 = s.particles.x[idx(s, 2)];
    const Vec3 c0 = 0.5 * (p1 + p2);
    // about z (perpendicular to the current axis) or about the current axis itself
    const Vec3 omega = axial ? Vec3(150 * (p1 - p2).normalized()) : Vec3(0, 0, 100);
    const int steps = 15708;   // ~ pi/2 at 100 rad/s
    for (int k = 1; k <= steps; ++k) {
      rigid_state(s, omega, Vec3::Zero(), c0, p1, p2, k * dt);
      bm.add_forces();
    }
    const Mat3 R(Eigen::AngleAxisd(omega.norm() * steps * dt, omega.normalized()));
    const auto& b = bm.bonds()[0].state;
    auto close = [](const Vec3& got, const Vec3& want) { return (got - want).norm() <= 1e-9 * want.norm(); };
    INFO("omega " << omega.transpose() << ": Ft " << b.Ft.transpose() << " expected " << (R * pre.Ft).transpose());
    REQUIRE(close(b.Fn, R * pre.Fn));
    REQUIRE(close(b.Ft, R * pre.Ft));
    REQUIRE(close(b.Mn, R * pre.Mn));
    REQUIRE(close(b.Mt, R * pre.Mt));
  }
}

// Cantilever: N + 1 spheres in a line along x, spacing l = 2r x 1.005, each neighbour pair bonded;
// sphere 0 clamped (position and rotation held), tip load P (-z) on sphere N; mass-proportional
// damping (force -c m v, torque -c I w) takes it to static equilibrium.
// Equivalent beam: bond k carries the bending moment M_k and turns by theta_k = M_k / k_b with
// k_b = S_n J/2; a beam of bending stiffness EI turns by M l / EI over the length l, so
//   EI = k_b l = S_n (J/2) l.
// Shear: a bond's tangential displacement is Q / k_s with k_s = S_t A, a beam's shear strain is
// Q / (kappa G A) over l, so kappa G A = S_t A l. Timoshenko tip deflection, L = N l:
//   delta = P L^3 / (3 EI) + P L / (kappa G A).
// (The discrete chain gives exactly P L^3/(3 EI) (1 - 1/(4 N^2)) + P L/(kappa G A): the moments
// sit at the bond midpoints and the slope is integrated by the trapezoid rule; for N = 9 that is
// 0.3 % below the continuous beam.)
TEST_CASE("bonds: a bonded cantilever deflects as the Timoshenko/Euler-Bernoulli beam", "[bonds]") {
  const int N = 9;
  const double l = 2 * r0 * 1.005;
  BondParams bp = bond_params(1e10, 5e9, 1e9, 1e9);
  bp.contact_radius_factor = 1.01;
  Simulation s;
  const int a = fixtures::add_mat(s, "a");
  auto ip = fixtures::frictionless(1.0);
  ip.bond = bp;
  s.materials.set_interaction(a, a, ip);
  for (int k = 0; k <= N; ++k) s.particles.add(k + 1, r0, rho, a, Vec3(k * l, 0, 0));
  s.params.gravity.setZero();
  s.params.dt = 2e-6;
  BondModel bm(s, 1);
  REQUIRE(bm.form_bonds() == static_cast<std::size_t>(N));
  const double L = N * l;
  const double EI = bp.normal_stiffness * J0 / 2 * l, kGA = bp.shear_stiffness * A0 * l;
  const double delta_EB = 1.0 / (3 * EI) * L * L * L;   // per unit load
  const double delta_T = delta_EB + L / kGA;
  const double P = 1e-3 * L / delta_T;                   // tip deflection 1e-3 L
  const double mu = m0 / l;
  const double w1 = 3.516 * std::sqrt(EI / (mu * L * L * L * L));   // first bending mode, rad/s
  const double c = 2 * w1;
  s.add_force_provider([&](Simulation& q) {
    auto& p = q.particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.f[i] -= c * p.mass[i] * p.v[i];
      p.t[i] -= c * p.inertia[i] * p.w[i];
      if (p.id[i] == N + 1) p.f[i].z() -= P;
    }
  });
  s.initialize();
  auto clamp = [&] {
    const Index i = idx(s, 1);
    s.particles.v[i].setZero();
    s.particles.w[i].setZero();
    s.particles.f[i].setZero();
    s.particles.t[i].setZero();
  };
  clamp();
  const long long steps = static_cast<long long>(30.0 / w1 / s.params.dt);
  for (long long k = 0; k < steps; ++k) {
    s.step();
    clamp();
  }
  const double got = -s.particles.x[idx(s, N + 1)].z();
  const double want = P * delta_T;
  const double want_discrete = P * (delta_EB * (1 - 1.0 / (4 * N * N)) + L / kGA);
  INFO("tip deflection " << got << " m, Timoshenko " << want << " m (rel. error " << (got - want) / want
                         << "), Euler-Bernoulli only " << P * delta_EB << " m, discrete chain " << want_discrete
                         << " m (rel. error " << (got - want_discrete) / want_discrete << "); " << steps << " steps");
  REQUIRE(s.max_speed() < 1e-6 * got * w1);   // settled
  REQUIRE(bm.broken() == 0);
  REQUIRE_THAT(got, WithinRel(want, 0.05));
  REQUIRE_THAT(got, WithinRel(want_discrete, 1e-4));
}

namespace {
// Lattice block of bonded spheres (ids 1..), equal radii, touching, jittered positions.
void lattice(Simulation& s, int nx, int ny, int nz, double r, int mat, unsigned seed, double jitter,
             double vmax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Id id = 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        Vec3 x(2 * r * i, 2 * r * j, 2 * r * k + r);
        x += jitter * r * Vec3(u(rng), u(rng), u(rng));
        const Vec3 v = vmax * Vec3(u(rng), u(rng), u(rng));
        s.particles.add(id++, r * (1 + 0.05 * u(rng)), s.materials.material(mat).density, mat, x, v);
      }
}
}  // namespace

TEST_CASE("bonds: formed exactly within the contact-radius rule, only where enabled", "[bonds]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a"), b = fixtures::add_mat(s, "b");
  auto ip = fixtures::frictionless(0.5);
  ip.bond = bond_params();
  ip.bond.contact_radius_factor = 1.08;
  s.materials.set_interaction(a, a, ip);
  s.materials.set_interaction(b, b, fixtures::frictionless(0.5));   // no bonds b-b
  auto ab = ip;
  ab.bond.contact_radius_factor = 1.03;
  s.materials.set_interaction(a, b, ab);
  lattice(s, 14, 12, 10, 0.5e-3, a, 3, 0.06, 0);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.x[i].x() > 6e-3) s.particles.material[i] = b;
  BondModel bm(s, 7);
  const std::size_t n = bm.form_bonds();
  REQUIRE(bm.form_bonds() == 0);   // once
  // brute force count of the pairs the rule admits
  std::size_t want = 0, want_ab = 0;
  const auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const int mi = p.material[i], mj = p.material[j];
      if (mi == b && mj == b) continue;
      const double f = mi == mj ? 1.08 : 1.03;
      if ((p.x[i] - p.x[j]).norm() <= (p.radius[i] + p.radius[j]) * f) {
        ++want;
        want_ab += mi != mj;
      }
    }
  INFO(n << " bonds formed, " << want << " pairs admitted by the rule (" << want_ab << " a-b)");
  REQUIRE(want > p.size());
  REQUIRE(want_ab > 0);
  REQUIRE(n == want);
  REQUIRE(bm.formed() == want);
  REQUIRE(bm.active() == want);
  double max_ratio = 0;
  std::size_t got_ab = 0;
  for (const Bond& bd : bm.bonds()) {
    const int mi = p.material[bd.ia], mj = p.material[bd.ib];
    REQUIRE(!(mi == b && mj == b));
    got_ab += mi != mj;
    const double f = mi == mj ? 1.08 : 1.03;
    const double ratio = (p.x[bd.ia] - p.x[bd.ib]).norm() / ((p.radius[bd.ia] + p.radius[bd.ib]) * f);
    max_ratio = std::max(max_ratio, ratio);
    REQUIRE(bd.a < bd.b);
    REQUIRE(p.id[bd.ia] == bd.a);
    REQUIRE_THAT(bd.coeffs.Rb, WithinRel(std::min(p.radius[bd.ia], p.radius[bd.ib]), 1e-15));
  }
  REQUIRE(got_ab == want_ab);
  REQUIRE(max_ratio <= 1.0);
  REQUIRE(max_ratio > 0.9);
  const auto per = bm.bonds_of_particle();
  std::size_t sum = 0;
  for (int c : per) sum += c;
  REQUIRE(sum == 2 * n);
  REQUIRE_THAT(bm.bonds_per_particle(), WithinRel(2.0 * n / p.size(), 1e-12));
}

TEST_CASE("bonds: per-bond spreads are uniform in +-spread and reproducible for a seed", "[bonds]") {
  auto make = [](Simulation& s, bool permute) {
    const int a = fixtures::add_mat(s, "a");
    auto ip = fixtures::frictionless(0.5);
    ip.bond = bond_params(1e9, 4e8, 2e5, 1e5);
    ip.bond.contact_radius_factor = 1.05;
    ip.bond.stiffness_spread = 0.2;
    ip.bond.strength_spread = 0.4;
    s.materials.set_interaction(a, a, ip);
    lattice(s, 10, 10, 6, 0.5e-3, a, 11, 0.02, 0);
    if (permute) {   // a different internal order must not change which bond gets which draw
      std::vector<Index> order(s.particles.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(order.size() - 1 - k);
      s.particles.permute(order);
    }
  };
  Simulation s1, s2, s3;
  make(s1, false);
  make(s2, true);
  make(s3, false);
  BondModel b1(s1, 42), b2(s2, 42), b3(s3, 43);
  b1.form_bonds();
  b2.form_bonds();
  b3.form_bonds();
  REQUIRE(b1.formed() > 500);
  REQUIRE(b1.formed() == b2.formed());
  std::size_t differ = 0;
  double kmin = 9, kmax = 0, smin = 9, smax = 0, ksum = 0;
  for (std::size_t k = 0; k < b1.bonds().size(); ++k) {
    const Bond &x = b1.bonds()[k], &y = b2.bonds()[k], &z = b3.bonds()[k];
    REQUIRE(x.a == y.a);
    REQUIRE(x.b == y.b);
    REQUIRE(x.coeffs.Sn == y.coeffs.Sn);
    REQUIRE(x.coeffs.tau_max == y.coeffs.tau_max);
    differ += x.coeffs.Sn != z.coeffs.Sn;
    const double kf = x.coeffs.Sn / 1e9, sf = x.coeffs.sigma_max / 2e5;
    REQUIRE_THAT(x.coeffs.St / 4e8, WithinRel(kf, 1e-14));    // one stiffness factor for both
    REQUIRE_THAT(x.coeffs.tau_max / 1e5, WithinRel(sf, 1e-14));
    kmin = std::min(kmin, kf), kmax = std::max(kmax, kf), smin = std::min(smin, sf), smax = std::max(smax, sf);
    ksum += kf;
  }
  INFO("stiffness factors in [" << kmin << ", " << kmax << "], strength factors in [" << smin << ", " << smax << "]");
  REQUIRE(differ > b1.formed() / 2);
  REQUIRE(kmin >= 0.8);
  REQUIRE(kmax <= 1.2);
  REQUIRE(kmin < 0.82);
  REQUIRE(kmax > 1.18);
  REQUIRE(smin >= 0.6);
  REQUIRE(smax <= 1.4);
  REQUIRE(smin < 0.63);
  REQUIRE(smax > 1.37);
  REQUIRE_THAT(ksum / b1.formed(), WithinAbs(1.0, 0.02));
}

namespace {
void breaking_block(Simulation& s, int threads = 1) {
  const int a = fixtures::add_mat(s, "a");
  auto ip = fixtures::frictionless(0.5);
  ip.static_friction = 0.5;
  ip.bond = bond_params(2e9, 1e9, 3e4, 3e4);
  ip.bond.contact_radius_factor = 1.1;
  ip.bond.stiffness_spread = 0.1;
  ip.bond.strength_spread = 0.3;
  s.materials.set_interaction(a, a, ip);
  for (auto& w : make_box("box", Vec3(-2e-3, -2e-3, 0), Vec3(12e-3, 12e-3, 8.5e-3), a)) s.walls.push_back(w);
  s.walls.back().velocity = Vec3(0, 0, -1.0);   // a lid that reaches the block after ~1 ms and crushes it
  lattice(s, 8, 8, 8, 0.5e-3, a, 5, 0.02, 0.3);
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.layer[i] = s.particles.x[i].z() < 4e-3 ? 1 : 0;
  s.params.dt = 5e-7;
  s.params.skin = 0.05e-3;
  s.params.sort_every_rebuilds = 1;
  s.params.threads = threads;
  s.params.parallel_min_particles = 1;
}
}  // namespace

TEST_CASE("bonds: save -> load -> continue is bit for bit the uninterrupted run", "[bonds]") {
  const auto path = std::filesystem::temp_directory_path() / "trench_bonds_ckpt_test.bin";
  const int steps = 3000;
  Simulation a;
  breaking_block(a);
  BondModel ba(a, 9);
  ba.set_formation_time(0);
  a.initialize();
  REQUIRE(ba.formed() > 1000);
  a.run(2 * steps);

  Simulation b;
  breaking_block(b);
  BondModel bb(b, 9);
  bb.set_formation_time(0);
  b.initialize();
  b.run(steps);
  write_checkpoint(path.string(), "bonds-test", b, bb.serialize());

  Simulation c;
  breaking_block(c);
  BondModel bc(c, 9);
  bc.set_formation_time(0);   // already formed in the saved state: must not form again
  const std::string extra = read_checkpoint(path.string(), "bonds-test", c);
  bc.deserialize(extra);
  REQUIRE(bc.formed() == bb.formed());
  c.run(steps);
  INFO("bonds formed " << ba.formed() << ", broken " << ba.broken() << " (at the checkpoint " << bb.broken()
                       << "), rebuilds " << a.rebuilds);
  REQUIRE(a.rebuilds > 5);
  REQUIRE(bb.broken() > 0);
  REQUIRE(ba.broken() > bb.broken());   // bonds broke after the checkpoint, too
  REQUIRE(fixtures::hash_state(a) == fixtures::hash_state(c));
  REQUIRE(ba.serialize() == bc.serialize());
  REQUIRE(ba.broken_by_layer() == bc.broken_by_layer());
  std::size_t by_layer = 0;
  for (auto k : ba.broken_by_layer()) by_layer += k;
  REQUIRE(by_layer == ba.broken());
  REQUIRE(ba.active() + ba.broken() == ba.formed());

  // refusals
  Simulation d;
  breaking_block(d);
  BondModel bd(d, 9);
  std::string bad = extra;
  bad[0] = 'X';
  REQUIRE_THROWS_WITH(bd.deserialize(bad), Catch::Contains("bad magic"));
  REQUIRE_THROWS_WITH(bd.deserialize(extra.substr(0, extra.size() - 5)), Catch::Contains("bond state"));
  std::string ver = extra;
  ver[8] = 7;
  REQUIRE_THROWS_WITH(bd.deserialize(ver), Catch::Contains("version 7"));
  d.particles.id[0] = 100000;   // a bonded particle that the case does not have
  REQUIRE_THROWS_WITH(bd.deserialize(extra), Catch::Contains("not in the simulation"));
  std::filesystem::remove(path);
}

TEST_CASE("bonds: deterministic run to run with two threads", "[bonds]") {
  std::uint64_t h[2];
  std::string st[2];
  for (int k = 0; k < 2; ++k) {
    Simulation s;
    breaking_block(s, 2);
    BondModel bm(s, 9);
    bm.form_bonds();
    s.initialize();
    s.run(1500);
    h[k] = fixtures::hash_state(s);
    st[k] = bm.serialize();
  }
  REQUIRE(h[0] == h[1]);
  REQUIRE(st[0] == st[1]);
}

TEST_CASE("bonds: the stable-step check includes the bond stiffness", "[bonds]") {
  SECTION("a dt too large for stiff bonds is refused naming the bond") {
    Simulation s;
    bonded_pair(s, bond_params(1e13, 5e12), 2e-7);
    BondModel bm(s, 1);
    REQUIRE(bm.form_bonds() == 1);
    REQUIRE_THROWS_WITH(s.initialize(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    Simulation u;   // the same pair without the bond accepts that dt
    BondParams off = bond_params(1e13, 5e12);
    off.enabled = false;
    bonded_pair(u, off, 2e-7);
    REQUIRE_NOTHROW(u.initialize());
    Simulation q;   // and so does a softer bond
    bonded_pair(q, bond_params(1e10, 5e9), 2e-7);
    BondModel qm(q, 1);
    qm.form_bonds();
    REQUIRE_NOTHROW(q.initialize());
    REQUIRE(q.time_step_report().limiting.find("bond") != std::string::npos);
  }
  SECTION("bond limits count only where bonds exist or can form") {
    // bond-enabled law, no bond model: no bond can act, the limit is left out and said so
    Simulation s;
    bonded_pair(s, bond_params(1e13, 5e12), 2e-7);
    REQUIRE_NOTHROW(s.initialize());
    REQUIRE(s.time_step_report().limiting.find("bond") == std::string::npos);
    REQUIRE(s.time_step_report().left_out.size() == 1);
    REQUIRE_THAT(s.time_step_report().left_out[0], Catch::Contains("bond") && Catch::Contains("no bond exists"));
    for (const auto& l : s.time_step_report().limits) REQUIRE(l.what.rfind("bond", 0) != 0);
    // a bond model that has not formed and has no formation time: still none
    Simulation m;
    bonded_pair(m, bond_params(1e13, 5e12), 2e-7);
    BondModel mm(m, 1);
    REQUIRE_NOTHROW(m.initialize());
    // forming them afterwards re-checks: the bonds' limit now refuses that dt
    REQUIRE_THROWS_WITH(mm.form_bonds(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    // a formation time makes them count from the start
    Simulation f;
    bonded_pair(f, bond_params(1e13, 5e12), 2e-7);
    BondModel fm(f, 1);
    fm.set_formation_time(0.0);
    REQUIRE_THROWS_WITH(f.initialize(), Catch::Contains("time step too large") && Catch::Contains("bond"));
    // after every bond broke... the pair of materials holds no active bond: a fresh report leaves
    // the limit out again (dt is never raised during a run, only the report changes)
    Simulation b;
    bonded_pair(b, bond_params(1e10, 5e9, 1.0, 1.0), 1e-7);
    b.particles.v[1] = Vec3(1.0, 0, 0);
    BondModel bb(b, 1);
    bb.form_bonds();
    b.initialize();
    REQUIRE(b.time_step_report().limiting.find("bond") != std::string::npos);
    b.run(50);
    REQUIRE(bb.active() == 0);
    REQUIRE(b.time_step_report_at(b.params.dt).limiting.find("bond") == std::string::npos);
  }
  SECTION("choose_time_step names what chose dt") {
    TimeStepReport r;
    r.rayleigh = 1e-4;
    r.stable = 1e-4;
    r.limiting = "hertz soil-soil";
    REQUIRE(choose_time_step(r, 0.15, 0.3) == Approx(1.5e-5));
    REQUIRE_THAT(r.dt_set_by, Catch::Contains("Rayleigh"));
    REQUIRE(choose_time_step(r, 0.5, 0.3) == Approx(0.27e-4));
    REQUIRE_THAT(r.dt_set_by, Catch::Contains("stable step") && Catch::Contains("hertz soil-soil"));
  }
  // The twist and bending limits must be the real stability limits of those modes: the pure mode
  // of a bonded pair stays bounded just below the reported limit and grows just above it.
  for (const bool bending : {false, true}) {
    auto amplitude = [&](double factor) {
      Simulation s;
      bonded_pair(s, bond_params(1e10, bending ? 2e9 : 8e9), 1e-6);
      s.params.force_time_step = true;
      auto rep = compute_time_step_report(s.particles, s.materials, s.walls, 1e-6, 2.0);
      double lim = 0;
      for (const auto& l : rep.limits)
        if (l.what.rfind(bending ? "bond bending" : "bond twist", 0) == 0) lim = l.step;
      REQUIRE(lim > 0);
      s.params.dt = factor * lim;
      const double W = 1.0;
      if (bending) {   // antisymmetric rotation about z: the bond points do not slide
        s.particles.w[0] = Vec3(0, 0, W);
        s.particles.w[1] = Vec3(0, 0, -W);
      } else {
        s.particles.w[1] = Vec3(W, 0, 0);
      }
      BondModel bm(s, 1);
      bm.form_bonds();
      s.initialize();
      double wmax = 0;
      for (int k = 0; k < 3000 && wmax < 1e6; ++k) {
        s.step();
        wmax = std::max(wmax, s.particles.w[0].norm());
      }
      return wmax / W;
    };
    const double below = amplitude(0.98), above = amplitude(1.02);
    INFO((bending ? "bending" : "twist") << ": spin amplitude at 0.98 x limit " << below << ", at 1.02 x " << above);
    REQUIRE(below < 2);
    REQUIRE(above > 1e3);
  }
}
