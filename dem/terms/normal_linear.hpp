#pragma once
// Slot: normal.  Model: linear_spring_dashpot (the linear spring and dashpot of Cundall & Strack
// 1979), selected per interaction with normal_model = "linear_spring_dashpot". A plug-in term
// (dem/terms/plugin.hpp): this file is all of it. It replaces the Hertz force and the Tsuji normal
// damping of its contact:
//   F_n = k_n delta - c v_n                  [N]   (v_n < 0 approaching, delta > 0 in contact)
//   c   = 2 zeta sqrt(m* k_n)                [N s/m]
//   zeta = -ln e / sqrt(ln^2 e + pi^2)       [-]   from the entry's restitution e
// A head-on impact is a damped oscillator: it lasts t_c = pi / omega_d, omega_d =
// sqrt(k_n/m* - (c/(2 m*))^2), and rebounds with exactly e = exp(-c pi / (2 m* omega_d)), for every
// impact speed and pair mass. The total force is not clamped at zero (the dashpot pulls a little
// at the end of the rebound): that is the textbook law, and what makes e exact. The contact ends
// when delta returns to 0.
// The other terms get S_n = k_n, the geometric contact radius a = sqrt(R* delta) (Mindlin's
// tangential stiffness 8 G* a and the Tsuji tangential damping stay as they are) and the elastic
// force as friction load. It cannot be combined with JKR cohesion (whose force law replaces the
// normal force). Explicit-integration limit: 2 sqrt(m*/k_n) (the undamped period / pi).
// Parameters: k_n [N/m] (pair), e [-] (pair, shared with damping:tsuji).  History: none.
// Resolved law: [0] k_n, [1] zeta.
#include <cmath>
#include <numbers>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"
#include "dem/terms/plugin.hpp"

namespace dem::terms {

struct NormalLinearSpringDashpot {
  static NormalResult normal(const ContactGeometry& g, const double* law) {
    NormalResult r;
    r.a = std::sqrt(g.R * g.delta);
    r.f_elastic = law[0] * g.delta;
    r.S_n = law[0];
    r.friction_load = r.f_elastic;
    return r;
  }
  static double damping(const ContactGeometry& g, const double* law, const NormalResult&) {
    return -2.0 * law[1] * std::sqrt(law[0] * g.m) * g.vn;
  }
  // The damping ratio that gives restitution e (1 -> 0).
  static double damping_ratio(double e) {
    if (e >= 1.0) return 0.0;
    const double l = std::log(e);
    return -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }
  static void resolve(const InteractionParams& p, const std::string&, double* law) {
    law[0] = stored_get<"normal_stiffness">(p);
    law[1] = damping_ratio(p.restitution);
  }
  static double stable_step(const double* law, double mstar) { return 2 * std::sqrt(mstar / law[0]); }
};

inline constexpr TermHooks kNormalLinearHooks{.resolve = NormalLinearSpringDashpot::resolve,
                                              .normal = NormalLinearSpringDashpot::normal,
                                              .damping = NormalLinearSpringDashpot::damping,
                                              .stable_step = NormalLinearSpringDashpot::stable_step,
                                              .limit_name = "linear"};
inline constexpr ParamSpec kNormalLinearParams[] = {
    {.key = "normal_stiffness", .unit = "N/m", .meaning = "linear normal spring stiffness k_n", .def = 0.0,
     .lo = {0.0, false}, .mix = Mix::Geometric, .get = stored_get<"normal_stiffness">,
     .set = stored_set<"normal_stiffness">, .required = true},
};
inline constexpr const char* kNormalLinearExcludes[] = {"cohesion:jkr"};
inline constexpr TermDecl kNormalLinear{
    .slot = "normal", .model = "linear_spring_dashpot", .header = "dem/terms/normal_linear.hpp",
    .params = kNormalLinearParams, .excludes = kNormalLinearExcludes,
    .source = "Cundall & Strack 1979: F = k_n delta - c v_n, c = 2 zeta sqrt(m* k_n), "
              "zeta = -ln e / sqrt(ln^2 e + pi^2); t_c = pi / omega_d",
    .hooks = &kNormalLinearHooks};

}  // namespace dem::terms
