// Bonding V2 (dem/terms/bond_v2.hpp, dem/bonds.hpp) against closed-form results: the bond's
// stiffness, its breaking, rigid motion and a bonded beam. Formation: test_bond_formation.cpp;
// state files, determinism and the time step: test_bond_state.cpp. Set-up: bond_fixtures.hpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>

#include "bond_fixtures.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "fixtures.hpp"

using namespace dem;
using namespace bond_fixtures;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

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
