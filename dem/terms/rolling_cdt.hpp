#pragma once
// Slot: rolling.  Model: constant_torque (EDEM's default "type A": constant directional torque).
// Source: Ai et al. (2011) model A; EDEM manual:  tau_i = -mu_r F_n R_i w_hat.
//   R_i is the distance from particle i's centre to the contact point; w_hat the direction of the
//   relative rolling angular velocity (w_i - w_j without its twist part); the partner receives
//   tau_j = +mu_r F_n R_j w_hat (it rolls the other way relative to i). F_n is the contact's
//   friction load (the elastic normal force; |F + 2 f_c| with JKR).
//   The torque is limited so that it cannot reverse the relative rolling within one step
//   (|tau| <= I_roll |w_roll| / dt); without that limit a constant torque chatters at rest.
// Parameters: mu_r [-].  History: none.
#include <cmath>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct RollingCdt {
  // Adds the rolling torques of the contact to out.
  static void torque(const ContactGeometry& g, const ContactLaw& L, const NormalResult& nr,
                     ContactOutput& out) {
    const double w = g.w_roll.norm();
    if (w <= 0) return;
    double mag = L.mu_r * nr.friction_load;        // per unit lever arm, N
    const double lmax = g.li > g.lj ? g.li : g.lj;
    // cap = I_roll w / (dt lmax), compared without a division (divided only when it binds)
    if (mag * g.dt * lmax > g.I_roll * w) mag = g.I_roll * w / (g.dt * lmax);
    const Vec3 m = (-mag / w) * g.w_roll;
    out.torque_i += g.li * m;
    out.torque_j -= g.lj * m;
  }
};

// rolling_friction is shared with rolling:elastic_plastic (the registry reads a key once; its
// test holds the two declarations equal).
inline constexpr ParamSpec kRollingCdtParams[] = {
    {.key = "rolling_friction", .unit = "-", .meaning = "rolling friction coefficient mu_r", .def = 0.0,
     .lo = {0.0, true}, .mix = Mix::Arithmetic, .get = [](const InteractionParams& p) { return p.rolling_friction; },
     .set = [](InteractionParams& p, double v) { p.rolling_friction = v; }},
};
inline constexpr const char* kRollingCdtExcludes[] = {"rolling:elastic_plastic"};
inline constexpr TermDecl kRollingCdt{"rolling", "constant_torque", "dem/terms/rolling_cdt.hpp", kRollingCdtParams, {},
                                      kRollingCdtExcludes, "Ai et al. 2011 model A; EDEM: tau = -mu_r F_n R_i w_hat"};

}  // namespace dem::terms
