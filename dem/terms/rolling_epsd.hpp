#pragma once
// Slot: rolling.  Model: elastic_plastic (elastic–plastic spring–dashpot, EDEM "type C").
// Source: Ai, Chen, Rotter & Ooi (2011), model C; Iwashita & Oda (1998).
//   k_r = 2.25 S_n mu_r^2 R*^2 [N m/rad];  M^k <- M^k - k_r w_roll dt, |M^k| <= mu_r R* load;
//   M^d = -eta_r 2 sqrt(I_roll k_r) w_roll while the spring is not fully mobilised (else 0);
//   the spring torque is kept in the current tangent plane (length kept, like the shear spring).
// Parameters: mu_r [-], eta_r [-].  History: roll (Vec3, N m; seen from the pair's first particle).
#include <cmath>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct RollingEpsd {
  // its history slot (null where the term cannot act)
  static Vec3* spring(const ContactHistory& h) { return h.get<Vec3>(HistoryKey::roll); }
  static void clear(const ContactHistory& h) {
    if (Vec3* m = spring(h)) m->setZero();
  }
  static void torque(const ContactGeometry& g, const ContactLaw& L, const NormalResult& nr, Vec3& Mk,
                     ContactOutput& out) {
    const double kr = 2.25 * nr.S_n * L.mu_r * L.mu_r * g.R * g.R;
    const double mn = Mk.dot(g.n);
    if (mn != 0.0) {
      Mk -= mn * g.n;
      const double rem2 = Mk.squaredNorm();
      if (rem2 > 0) Mk *= keep_length_factor(mn * mn / rem2);
    }
    Mk -= kr * g.dt * g.w_roll;
    const double mmax = L.mu_r * g.R * nr.friction_load;
    const double m2 = Mk.squaredNorm();
    Vec3 M = Mk;
    if (m2 > mmax * mmax) {
      Mk *= mmax / std::sqrt(m2);
      M = Mk;
    } else {
      M -= L.eta_r * 2.0 * std::sqrt(g.I_roll * kr) * g.w_roll;
    }
    out.torque_i += M;
    out.torque_j -= M;
  }
};

inline constexpr ParamSpec kRollingEpsdParams[] = {
    {.key = "rolling_friction", .unit = "-", .meaning = "rolling friction coefficient mu_r", .def = 0.0,
     .lo = {0.0, true}, .mix = Mix::Arithmetic, .get = [](const InteractionParams& p) { return p.rolling_friction; },
     .set = [](InteractionParams& p, double v) { p.rolling_friction = v; }},
    {.key = "rolling_damping", .unit = "-", .meaning = "viscous damping ratio eta_r", .def = 0.3, .lo = {0.0, true},
     .mix = Mix::Arithmetic, .get = [](const InteractionParams& p) { return p.rolling_damping; },
     .set = [](InteractionParams& p, double v) { p.rolling_damping = v; }},
};
inline constexpr HistorySlotDecl kRollingEpsdHistory[] = {
    {.key = HistoryKey::roll, .name = "roll", .type = HistoryType::Vec3, .unit = "N m",
     .meaning = "rolling spring torque M^k", .negate_on_swap = true},
};
static_assert(kRollingEpsdHistory[0].type == history_type<Vec3>);   // spring()
inline constexpr const char* kRollingEpsdExcludes[] = {"rolling:constant_torque"};
inline constexpr TermDecl kRollingEpsd{"rolling", "elastic_plastic", "dem/terms/rolling_epsd.hpp", kRollingEpsdParams,
                                       kRollingEpsdHistory, kRollingEpsdExcludes,
                                       "Ai et al. 2011 model C: k_r = 2.25 k_n mu_r^2 R*^2, |M| <= mu_r R* F_n"};

}  // namespace dem::terms
