#pragma once
// The contact law of one contact: the terms of its interaction-table entry, run in slot order
// (normal or cohesion -> damping -> tangential -> rolling). The composition is written here, by
// hand and at compile time: a term with a model choice is a branch on a flag of the pair's
// resolved ContactLaw (L.jkr, L.linear, L.rolling), never a lookup or a virtual call. Used unchanged for particle–particle,
// particle–wall and particle–triangle contacts; only the geometry differs (DESIGN.md §3).
// Bonds (Bonding V2) act on bonded pairs in addition and live in dem/bonds.hpp.
#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/cohesion_jkr.hpp"
#include "dem/terms/damping_tsuji.hpp"
#include "dem/terms/normal_hertz.hpp"
#include "dem/terms/normal_linear.hpp"
#include "dem/terms/rolling_cdt.hpp"
#include "dem/terms/rolling_epsd.hpp"
#include "dem/terms/tangential_mindlin.hpp"

namespace dem {

inline void evaluate_contact(const ContactGeometry& g, const ContactLaw& L, const ContactHistory& h,
                             ContactOutput& out) {
  NormalResult nr;
  bool active;
  if (L.jkr) {
    active = terms::CohesionJkr::normal(g, L, *h.flags, nr, h.jkr_s);
  } else if (L.linear) [[unlikely]] {
    active = g.delta > 0;
    if (active) nr = terms::NormalLinearSpringDashpot::normal(g, L);
  } else {
    active = g.delta > 0;
    if (active) nr = terms::NormalHertz::normal(g, L);
  }
  if (!active) {
    if (h.shear) h.shear->setZero();
    if (h.roll) h.roll->setZero();
    return;
  }
  out.touching = true;
  double fd;
  if (L.linear) [[unlikely]] {
    fd = terms::NormalLinearSpringDashpot::damping(g, L);    // not clamped (normal_linear.hpp)
  } else {
    fd = terms::DampingTsuji::normal(g, L, nr);
    if (!L.jkr && nr.f_elastic + fd < 0) fd = -nr.f_elastic;   // no tension without adhesion
  }
  const Vec3 ft = h.shear ? terms::TangentialMindlin::force(g, L, nr, *h.shear) : Vec3::Zero();
  out.fn_elastic = nr.f_elastic;
  out.fn_damping = fd;
  out.force = (nr.f_elastic + fd) * g.n + ft;
  const Vec3 nxf = g.n.cross(ft);
  out.torque_i = -g.li * nxf;     // contact point at -l_i n from i
  out.torque_j = -g.lj * nxf;     // contact point at +l_j n from j, force -ft
  switch (L.rolling) {
    case RollingModel::None: break;
    case RollingModel::ConstantTorque: terms::RollingCdt::torque(g, L, nr, out); break;
    case RollingModel::ElasticPlastic: terms::RollingEpsd::torque(g, L, nr, *h.roll, out); break;
  }
}

}  // namespace dem
