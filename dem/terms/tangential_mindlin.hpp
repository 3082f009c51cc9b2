#pragma once
// Slot: tangential.  Model: mindlin (EDEM's Mindlin no-slip, with history and a Coulomb cap).
// Source: Mindlin (1949); Di Renzo & Di Maio (2004); DESIGN.md §5.
//   S_t = 8 G* a  [N/m],  F_t = -S_t xi - gamma_t v_t,  |F_t| <= mu_s * load
// xi is the accumulated tangential displacement: each step it is turned into the current
// tangent plane (keeping its length, so rigid rotation of the pair does not change it), then
// grows by v_t dt. At the cap the force is scaled to mu_s * load and xi is reset to the spring
// displacement consistent with the capped force (slip).
// Parameters: G* [Pa], mu_s [-].  History: shear (Vec3, m; seen from the pair's first particle).
#include <cmath>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/damping_tsuji.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct TangentialMindlin {
  // its history slot (null where the term cannot act)
  static Vec3* spring(const ContactHistory& h) { return h.get<Vec3>(HistoryKey::shear); }
  static void clear(const ContactHistory& h) {
    if (Vec3* xi = spring(h)) xi->setZero();
  }
  static Vec3 force(const ContactGeometry& g, const ContactLaw& L, const NormalResult& nr, Vec3& xi) {
    const double S_t = 8.0 * L.G_star * nr.a;
    const double xn = xi.dot(g.n);
    if (xn != 0.0) {
      xi -= xn * g.n;
      const double rem2 = xi.squaredNorm();
      if (rem2 > 0) xi *= keep_length_factor(xn * xn / rem2);
    }
    xi += g.vt * g.dt;
    const double gt = DampingTsuji::tangential_coefficient(g, L, S_t);
    Vec3 ft = -S_t * xi - gt * g.vt;
    const double limit = L.mu_s * nr.friction_load;
    const double f2 = ft.squaredNorm();
    if (f2 > limit * limit) {
      ft *= limit / std::sqrt(f2);
      if (S_t > 0) xi = -(ft + gt * g.vt) / S_t;
    }
    return ft;
  }
};

inline constexpr ParamSpec kTangentialMindlinParams[] = {
    {.key = "static_friction", .unit = "-", .meaning = "Coulomb friction coefficient mu_s", .def = 0.5,
     .lo = {0.0, true}, .mix = Mix::Arithmetic, .get = [](const InteractionParams& p) { return p.static_friction; },
     .set = [](InteractionParams& p, double v) { p.static_friction = v; }},
};
inline constexpr HistorySlotDecl kTangentialMindlinHistory[] = {
    {.key = HistoryKey::shear, .name = "shear", .type = HistoryType::Vec3, .unit = "m",
     .meaning = "accumulated tangential spring displacement xi", .negate_on_swap = true},
};
static_assert(kTangentialMindlinHistory[0].type == history_type<Vec3>);   // spring()
inline constexpr TermDecl kTangentialMindlin{"tangential", "mindlin", "dem/terms/tangential_mindlin.hpp",
                                             kTangentialMindlinParams, kTangentialMindlinHistory, {},
                                             "Mindlin 1949; EDEM: S_t = 8 G* sqrt(R* delta), |F_t| <= mu_s F_n"};

}  // namespace dem::terms
