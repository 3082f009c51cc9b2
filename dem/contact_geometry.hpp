#pragma once
// Contact geometry, computed once per contact where the pair, wall or triangle is known
// (DESIGN.md §7.3–7.4). The terms in dem/terms/ only read it.
//
// Convention: the normal n points from the partner (j) to particle i; the overlap delta is
// positive in compression, negative in a gap. A wall or a tool triangle is a partner of
// infinite radius and mass, so R = r_i, m = m_i and its lever arm is zero.
#include <cmath>

#include "dem/history.hpp"
#include "dem/types.hpp"

namespace dem {

struct ContactGeometry {
  Vec3 n;            // unit normal, partner -> particle i
  double delta;      // overlap, m
  double R;          // reduced radius R* = r_i r_j / (r_i + r_j), m
  double m;          // reduced mass m* = m_i m_j / (m_i + m_j), kg
  double li, lj;     // lever arms centre -> contact point, m (lj = 0 for a wall)
  double vn;         // normal relative velocity (v_i - v_j at the contact) . n, m/s (< 0 approaching)
  Vec3 vt;           // tangential relative velocity at the contact point, m/s
  Vec3 w_roll;       // relative angular velocity w_i - w_j without its twist (normal) part, rad/s
  double I_roll;     // reduced rolling inertia 1/(1/(I_i+m_i l_i^2) + 1/(I_j+m_j l_j^2)), kg m^2
  double dt;         // time step, s
};

// What the normal-force slot (Hertz, or JKR V2 which supersedes it) gives the other terms.
struct NormalResult {
  double f_elastic = 0;   // elastic normal force, N (> 0 repulsive, < 0 adhesive)
  double a = 0;           // contact radius, m
  double S_n = 0;         // normal stiffness 2 E* a, N/m
  double friction_load = 0;  // normal load that limits friction and rolling, N (>= 0)
};

// A contact's history (ContactHistory: its record and the offsets of the slots by key) is
// dem/history.hpp's; each term gets its own slots from it.

// Force and torques one contact produces.
struct ContactOutput {
  Vec3 force = Vec3::Zero();     // on i (the partner gets -force)
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  // per-term contributions to the normal force (the tangential part is force minus these), for
  // attribution of the tool force
  double fn_elastic = 0, fn_damping = 0;
  bool touching = false;
};

// Factor that restores a vector's length after its normal component was removed, given
// q = (removed normal part)^2 / (remaining length)^2: sqrt(1 + q). For the tiny turns of one
// time step (q < 1e-6) its series 1 + q/2 - q^2/8 is exact to 1e-18 and avoids a square root.
inline double keep_length_factor(double q) {
  return q < 1e-6 ? 1.0 + q * (0.5 - 0.125 * q) : std::sqrt(1.0 + q);
}

}  // namespace dem
