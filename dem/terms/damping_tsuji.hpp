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

}  // namespace dem::terms
