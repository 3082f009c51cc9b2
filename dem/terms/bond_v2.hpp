#pragma once
// Slot: bond.  Model: bonding_v2 (EDEM "Hertz-Mindlin with Bonding V2"; the parallel bond of
// Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329-1364).
// Source: the paper (Hao et al. 2025, Agronomy 15, 1421), Sec. 2.2, Eqs. (3)-(10):
//   dFn = -v_n S_n A dt            [N]     A = pi R_b^2           [m^2]
//   dFt = -v_t S_t A dt            [N]     J = pi R_b^4 / 2       [m^4]
//   dMn = -w_n S_t J dt            [N m]   R_b = disk_scale x min(r_i, r_j)   [m]
//   dMt = -w_t S_n (J/2) dt        [N m]
//   break when  sigma = max(0, -Fn.n)/A + 2 |Mt| R_b / J  > sigma_max            [Pa]
//          or   tau   = |Ft|/A + |Mn| R_b / J             > tau_max              [Pa]
//   (only tension counts toward sigma: a compressive normal force never breaks a bond);
//   or, EDEM's contact rule (BondParams::break_on_separation, the default), when the centre
//   distance exceeds max_distance = (r_i + r_j) x contact_radius_factor: the bond lives in the
//   contact of the two contact spheres and goes with it (EDEM manual, Bonding V2: the bonds act
//   beyond physical contact only as far as the contact radius reaches).
// v and w are relative, i minus j, at the bond (the contact point at the middle of the
// gap/overlap, lever arms l_i = r_i - delta/2, l_j = r_j - delta/2 as in the pair contacts):
//   v_rel = v_i - v_j - (l_i w_i + l_j w_j) x n,   w_rel = w_i - w_j,
// split into normal (along the current axis n, from j to i) and tangential parts.
// Objectivity: before the increment the stored vectors are turned with the bond, first by the
// smallest rotation that takes the previous axis onto the current one, then about the axis by the
// pair's mean spin 0.5 (w_i + w_j).n dt, so that a rigid rotation of the bonded pair leaves the
// stored forces and moments unchanged in the pair's frame (no force is created by it).
// Forces/torques: on i  F = Fn + Ft,  T_i = Mn + Mt - l_i n x Ft;
//                 on j  -F,           T_j = -(Mn + Mt) - l_j n x Ft.
// The bond acts in parallel with the pair's base contact law (Hertz-Mindlin / JKR, computed by the
// Simulation's pair loop); once broken only the base law remains.
// Parameters (per bond, after the spreads of dem/bonds.hpp): S_n [N/m^3], S_t [N/m^3],
//   sigma_max [Pa], tau_max [Pa], R_b [m].
// History (per bond): axis (Vec3, -), Fn, Ft (Vec3, N), Mn, Mt (Vec3, N m), all in world axes,
//   acting on particle i (the lower id of the pair).
// Cannot be combined with: nothing (it adds to whichever base law the pair has).
#include <cmath>
#include <numbers>

#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"
#include "dem/types.hpp"

namespace dem::terms {

struct BondCoeffs {
  double Rb = 0;          // bond radius, m
  double Sn = 0, St = 0;  // stiffness per unit area, N/m^3
  double sigma_max = 0, tau_max = 0;   // strengths, Pa
  double max_distance = 0;             // m; > 0: the bond breaks when the centres are farther apart
  double area() const { return std::numbers::pi * Rb * Rb; }
  double polar() const { return std::numbers::pi * Rb * Rb * Rb * Rb / 2; }
};

struct BondState {
  Vec3 axis = Vec3::UnitX();   // bond axis at the last update (unit, j -> i)
  Vec3 Fn = Vec3::Zero(), Ft = Vec3::Zero(), Mn = Vec3::Zero(), Mt = Vec3::Zero();
};

// The bond's kinematics, computed once where the pair is known (dem/bonds.cpp).
struct BondGeometry {
  Vec3 n;          // unit axis, j -> i
  double li, lj;   // lever arms centre -> bond point, m
  Vec3 v_rel;      // v_i - v_j at the bond point, m/s
  Vec3 w_rel;      // w_i - w_j, rad/s
  double spin;     // 0.5 (w_i + w_j) . n, rad/s
  double dist;     // centre distance, m
  double dt;       // s
};

struct BondResult {
  Vec3 force = Vec3::Zero();      // on i (j gets -force)
  Vec3 torque_i = Vec3::Zero(), torque_j = Vec3::Zero();
  double sigma = 0, tau = 0;      // Pa
  bool broken = false;
  bool separated = false;         // broken because dist > max_distance (not by stress)
};

struct BondV2 {
  // Turns v by the rotation taking unit a onto unit b (Rodrigues, exact for a . b > -1).
  static Vec3 turn(const Vec3& v, const Vec3& a, const Vec3& b) {
    const Vec3 k = a.cross(b);
    const double c = a.dot(b);
    if (c <= -1.0 + 1e-12) return -v;   // axis reversed within one step: not physical, keep magnitude
    return c * v + k.cross(v) + (k.dot(v) / (1.0 + c)) * k;
  }
  // Rotation of v about unit n by angle th.
  static Vec3 spin_about(const Vec3& v, const Vec3& n, double th) {
    if (th == 0) return v;
    const double c = std::cos(th), s = std::sin(th);
    return c * v + s * n.cross(v) + ((1 - c) * n.dot(v)) * n;
  }

  // Advances the bond by one step and gives its force and torques. On break, out.broken is set
  // and the force is zero (the stored state is left as it was at the break, for reporting).
  static void update(const BondGeometry& g, const BondCoeffs& c, BondState& s, BondResult& out) {
    const Vec3& n = g.n;
    // 1. turn the stored vectors with the bond
    if (s.axis != n) {
      s.Fn = turn(s.Fn, s.axis, n);
      s.Ft = turn(s.Ft, s.axis, n);
      s.Mn = turn(s.Mn, s.axis, n);
      s.Mt = turn(s.Mt, s.axis, n);
    }
    const double th = g.spin * g.dt;
    s.Ft = spin_about(s.Ft, n, th);
    s.Mt = spin_about(s.Mt, n, th);
    // remove round-off drift out of the normal / tangent split
    const double fn0 = s.Fn.dot(n), mn0 = s.Mn.dot(n);
    s.Ft -= s.Ft.dot(n) * n;
    s.Mt -= s.Mt.dot(n) * n;
    s.axis = n;
    // 2. increments, Eqs. (3)-(6)
    const double A = c.area(), J = c.polar();
    const double vn = g.v_rel.dot(n), wn = g.w_rel.dot(n);
    const Vec3 vt = g.v_rel - vn * n, wt = g.w_rel - wn * n;
    const double fn = fn0 - vn * c.Sn * A * g.dt;
    const double mn = mn0 - wn * c.St * J * g.dt;
    s.Fn = fn * n;
    s.Mn = mn * n;
    s.Ft -= (c.St * A * g.dt) * vt;
    s.Mt -= (c.Sn * 0.5 * J * g.dt) * wt;
    // 3. strength check, Eqs. (9)-(10); fn < 0 is tension (force on i pointing towards j)
    out.sigma = (fn < 0 ? -fn : 0.0) / A + 2.0 * s.Mt.norm() * c.Rb / J;
    out.tau = s.Ft.norm() / A + std::abs(mn) * c.Rb / J;
    out.separated = c.max_distance > 0 && g.dist > c.max_distance;
    if (out.sigma > c.sigma_max || out.tau > c.tau_max || out.separated) {
      out.broken = true;
      out.force.setZero();
      out.torque_i.setZero();
      out.torque_j.setZero();
      return;
    }
    // 4. forces and torques
    out.force = s.Fn + s.Ft;
    const Vec3 m = s.Mn + s.Mt;
    const Vec3 nxf = n.cross(s.Ft);
    out.torque_i = m - g.li * nxf;
    out.torque_j = -m - g.lj * nxf;
  }
};

// The bond is on where `bond = true` (soil bin layers, lab soil) or, in a [[interactions]] entry,
// where its required keys are given. Its parameters reset to their defaults when it is off.
inline constexpr ParamSpec kBondV2Params[] = {
    {.key = "bond", .unit = "bool", .meaning = "Bonding V2 bonds between this pair", .type = ParamType::Boolean,
     .def = 0, .mix = Mix::All, .get = [](const InteractionParams& p) { return p.bond.enabled ? 1.0 : 0.0; },
     .set = [](InteractionParams& p, double v) { p.bond.enabled = v != 0; }, .is_switch = true},
    {.key = "bond_normal_stiffness", .unit = "N/m^3", .meaning = "normal stiffness per unit area S_n",
     .lo = {0.0, false}, .mix = Mix::Geometric, .get = [](const InteractionParams& p) { return p.bond.normal_stiffness; },
     .set = [](InteractionParams& p, double v) { p.bond.normal_stiffness = v; }, .required = true},
    {.key = "bond_shear_stiffness", .unit = "N/m^3", .meaning = "shear stiffness per unit area S_t",
     .lo = {0.0, false}, .mix = Mix::Geometric, .get = [](const InteractionParams& p) { return p.bond.shear_stiffness; },
     .set = [](InteractionParams& p, double v) { p.bond.shear_stiffness = v; }, .required = true},
    {.key = "bond_normal_strength", .unit = "Pa", .meaning = "normal (tensile) strength sigma_max",
     .lo = {0.0, false}, .mix = Mix::Min, .get = [](const InteractionParams& p) { return p.bond.normal_strength; },
     .set = [](InteractionParams& p, double v) { p.bond.normal_strength = v; }, .required = true},
    {.key = "bond_shear_strength", .unit = "Pa", .meaning = "shear strength tau_max",
     .lo = {0.0, false}, .mix = Mix::Min, .get = [](const InteractionParams& p) { return p.bond.shear_strength; },
     .set = [](InteractionParams& p, double v) { p.bond.shear_strength = v; }, .required = true},
    {.key = "bond_disk_scale", .unit = "-", .meaning = "R_b = bond_disk_scale x min(r_i, r_j)", .def = 1.0,
     .lo = {0.0, false}, .mix = Mix::Arithmetic, .get = [](const InteractionParams& p) { return p.bond.disk_scale; },
     .set = [](InteractionParams& p, double v) { p.bond.disk_scale = v; }},
    {.key = "bond_contact_radius_factor", .unit = "-", .meaning = "bonds form where distance <= (r_i + r_j) x factor",
     .def = 1.0, .lo = {1.0, true}, .expected = "a factor >= 1", .mix = Mix::Arithmetic,
     .get = [](const InteractionParams& p) { return p.bond.contact_radius_factor; },
     .set = [](InteractionParams& p, double v) { p.bond.contact_radius_factor = v; }},
    {.key = "bond_break_on_separation", .unit = "bool",
     .meaning = "true (EDEM): a bond also breaks when distance > (r_i + r_j) x factor", .type = ParamType::Boolean,
     .def = 1, .mix = Mix::All, .get = [](const InteractionParams& p) { return p.bond.break_on_separation ? 1.0 : 0.0; },
     .set = [](InteractionParams& p, double v) { p.bond.break_on_separation = v != 0; }},
    {.key = "bond_stiffness_spread", .unit = "-", .meaning = "uniform +-fraction of S_n, S_t per bond (seeded)",
     .def = 0.0, .lo = {0.0, true}, .hi = {1.0, false}, .expected = "a fraction in [0, 1)", .mix = Mix::Arithmetic,
     .get = [](const InteractionParams& p) { return p.bond.stiffness_spread; },
     .set = [](InteractionParams& p, double v) { p.bond.stiffness_spread = v; }},
    {.key = "bond_strength_spread", .unit = "-", .meaning = "uniform +-fraction of sigma_max, tau_max per bond (seeded)",
     .def = 0.0, .lo = {0.0, true}, .hi = {1.0, false}, .expected = "a fraction in [0, 1)", .mix = Mix::Arithmetic,
     .get = [](const InteractionParams& p) { return p.bond.strength_spread; },
     .set = [](InteractionParams& p, double v) { p.bond.strength_spread = v; }},
};
inline constexpr const char* kBondV2State[] = {"axis (Vec3, -)", "Fn (Vec3, N)", "Ft (Vec3, N)", "Mn (Vec3, N m)",
                                                 "Mt (Vec3, N m)"};
inline constexpr TermDecl kBondV2{
    "bond", "bonding_v2", "dem/terms/bond_v2.hpp", kBondV2Params, {}, {},
    "Potyondy & Cundall 2004 parallel bond; paper Eq. (3)-(10): dFn = -v_n S_n A dt, dFt = -v_t S_t A dt, "
    "dMn = -w_n S_t J dt, dMt = -w_t S_n J/2 dt, A = pi R_b^2, J = pi R_b^4/2; break at "
    "sigma_max < Fn/A + 2 Mt R_b/J or tau_max < Ft/A + Mn R_b/J",
    kBondV2State};

}  // namespace dem::terms
