#pragma once
// Slot: damping.  Model: tsuji (viscous damping proportional to sqrt(S m*), Tsuji et al. 1992,
// in the form EDEM uses for Hertz–Mindlin; DESIGN.md §5):
//   F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n      [N],  S_n = 2 E* a
//   F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t      [N],  S_t = 8 G* a
// beta is chosen per interaction from the coefficient of restitution e by one of two rules:
//   "edem":  beta = -ln e / sqrt(ln^2 e + pi^2)  (EDEM's and LIGGGHTS' formula; it comes from the
//            linear spring–dashpot and, with a Hertz spring, gives a larger restitution than asked
//            for at low e: e = 0.1 asked gives about 0.25 in a normal impact);
//   "exact": beta solved once per interaction so that a normal Hertz impact rebounds with exactly
//            e (the restitution of this law is velocity independent, so one dimensionless impact
//            integration per e is enough).  Default.
// The total normal force of a non-adhesive contact is kept >= 0 (no tension without adhesion).
// Parameters: e [-] (pair), damping_model (pair).  History: none.
#include <cmath>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct DampingTsuji {
  static constexpr double kC = 1.8257418583505538;  // 2 sqrt(5/6)
  static double normal(const ContactGeometry& g, const ContactLaw& L, const NormalResult& nr) {
    return -kC * L.beta * std::sqrt(nr.S_n * g.m) * g.vn;
  }
  static double tangential_coefficient(const ContactGeometry& g, const ContactLaw& L, double S_t) {
    return kC * L.beta * std::sqrt(S_t * g.m);
  }
  // beta for the "exact" rule (dem/terms/damping_tsuji.cpp).
  static double beta_exact(double restitution);
  // Restitution of a normal Hertz impact with this damping and coefficient beta (integrated).
  static double impact_restitution(double beta);
};

inline constexpr Choice kDampingRules[] = {{"exact", static_cast<int>(DampingRule::Exact)},
                                           {"edem", static_cast<int>(DampingRule::Edem)}};
inline constexpr ParamSpec kDampingTsujiParams[] = {
    {.key = "restitution", .unit = "-", .meaning = "coefficient of restitution e", .def = 0.5, .lo = {0.0, false},
     .hi = {1.0, true}, .expected = "a coefficient of restitution in (0, 1]", .mix = Mix::Arithmetic,
     .get = [](const InteractionParams& p) { return p.restitution; },
     .set = [](InteractionParams& p, double v) { p.restitution = v; }, .required = true},
    {.key = "damping_model", .unit = "-", .meaning = "exact | edem (rule for beta)", .type = ParamType::Choice,
     .def = static_cast<int>(DampingRule::Exact), .mix = Mix::First,
     .get = [](const InteractionParams& p) { return static_cast<double>(static_cast<int>(p.damping_rule)); },
     .set = [](InteractionParams& p, double v) { p.damping_rule = static_cast<DampingRule>(static_cast<int>(v)); },
     .choices = kDampingRules},
};
inline constexpr TermDecl kDampingTsuji{"damping", "tsuji", "dem/terms/damping_tsuji.hpp", kDampingTsujiParams, {}, {},
                                        "Tsuji et al. 1992; EDEM: F_d = -2 sqrt(5/6) beta sqrt(S m*) v"};

}  // namespace dem::terms
