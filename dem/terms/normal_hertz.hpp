#pragma once
// Slot: normal.  Model: hertz.
// Source: Hertz (1882); EDEM Hertz–Mindlin (no slip) definition (DESIGN.md §5):
//   F_n = 4/3 E* sqrt(R*) delta^(3/2)   [N],   S_n = 2 E* sqrt(R* delta)   [N/m],
//   contact radius a = sqrt(R* delta)   [m].
// Parameters (from the pair's materials): E* [Pa].  History: none.
#include <cmath>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct NormalHertz {
  static NormalResult normal(const ContactGeometry& g, const ContactLaw& L) {
    NormalResult r;
    if (g.delta <= 0) return r;
    r.a = std::sqrt(g.R * g.delta);
    r.f_elastic = (4.0 / 3.0) * L.E_star * r.a * g.delta;   // = 4/3 E* sqrt(R) delta^1.5
    r.S_n = 2.0 * L.E_star * r.a;
    r.friction_load = r.f_elastic;
    return r;
  }
};

// Material data (read with [[materials]], not per interaction).
inline constexpr ParamSpec kNormalHertzParams[] = {
    {.key = "youngs_modulus|shear_modulus", .unit = "Pa", .meaning = "material stiffness, gives E*"},
    {.key = "poisson", .unit = "-", .meaning = "Poisson's ratio"},
};
inline constexpr TermDecl kNormalHertz{"normal", "hertz", "dem/terms/normal_hertz.hpp", kNormalHertzParams, {}, {},
                                       "Hertz 1882; EDEM Hertz-Mindlin: F = 4/3 E* sqrt(R*) delta^1.5"};

}  // namespace dem::terms
