#pragma once
// The contact law of one contact: the terms of its interaction-table entry, run in slot order
// (normal or cohesion -> damping -> tangential -> rolling). The composition is written here, by
// hand and at compile time for the shipped terms: a term with a model choice is a branch on a flag
// of the pair's resolved ContactLaw (L.jkr, L.rolling), never a lookup or a virtual call. A plug-in
// normal term (dem/terms/plugin.hpp: a term added as its file and a registry row) is tested once
// at the top through its resolved law's pointer and run out of line (evaluate_plugin_normal).
// Used unchanged for particle–particle, particle–wall and particle–triangle contacts; only the
// geometry differs (DESIGN.md §3).
// Each term reads its own history slots from the contact's ContactHistory (dem/history.hpp).
// Bonds (Bonding V2) act on bonded pairs in addition and live in dem/bonds.hpp.
#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"
#include "dem/terms/cohesion_jkr.hpp"
#include "dem/terms/damping_tsuji.hpp"
#include "dem/terms/normal_hertz.hpp"
#include "dem/terms/param_spec.hpp"
#include "dem/terms/plugin.hpp"
#include "dem/terms/rolling_cdt.hpp"
#include "dem/terms/rolling_epsd.hpp"
#include "dem/terms/tangential_mindlin.hpp"

namespace dem {

namespace detail {

// After the normal force: the tangential spring, its torques and the rolling torques (slot order).
// Flattened: everything it calls (the terms and Eigen's small-vector loops) is inlined into it,
// whatever the inliner's size budget of the file that includes it (the W1 benchmark measured the
// vector updates of the springs left out of line as 10 % of the pair stage).
[[gnu::flatten]] inline void tangential_and_rolling(const ContactGeometry& g, const ContactLaw& L, const ContactHistory& h,
                                   const NormalResult& nr, double fd, ContactOutput& out) {
  Vec3* const xi = terms::TangentialMindlin::spring(h);
  const Vec3 ft = xi ? terms::TangentialMindlin::force(g, L, nr, *xi) : Vec3::Zero();
  out.fn_elastic = nr.f_elastic;
  out.fn_damping = fd;
  out.force = (nr.f_elastic + fd) * g.n + ft;
  const Vec3 nxf = g.n.cross(ft);
  out.torque_i = -g.li * nxf;     // contact point at -l_i n from i
  out.torque_j = -g.lj * nxf;     // contact point at +l_j n from j, force -ft
  switch (L.rolling) {
    case RollingModel::None: break;
    case RollingModel::ConstantTorque: terms::RollingCdt::torque(g, L, nr, out); break;
    case RollingModel::ElasticPlastic: terms::RollingEpsd::torque(g, L, nr, *terms::RollingEpsd::spring(h), out); break;
  }
}

// The contact ended: the springs are released (the JKR term clears its own flags).
inline void clear_history(const ContactHistory& h) {
  terms::TangentialMindlin::clear(h);
  terms::RollingEpsd::clear(h);
}

// A pair with a plug-in normal term: its elastic force and its own damping (not clamped), then the
// shipped tangential and rolling terms. Kept out of line so that the Hertz / JKR path below is the
// code it was.
[[gnu::noinline, gnu::cold]] inline void evaluate_plugin_normal(const ContactGeometry& g, const ContactLaw& L,
                                                                const ContactHistory& h, ContactOutput& out) {
  if (!(g.delta > 0)) {
    clear_history(h);
    return;
  }
  out.touching = true;
  const terms::TermHooks& t = *L.normal_plugin->hooks;
  const NormalResult nr = t.normal(g, L.plugin_law);
  tangential_and_rolling(g, L, h, nr, t.damping(g, L.plugin_law, nr), out);
}

}  // namespace detail

inline void evaluate_contact(const ContactGeometry& g, const ContactLaw& L, const ContactHistory& h,
                             ContactOutput& out) {
  if (L.normal_plugin) [[unlikely]] {
    detail::evaluate_plugin_normal(g, L, h, out);
    return;
  }
  NormalResult nr;
  bool active;
  if (L.jkr) {
    active = terms::CohesionJkr::normal(g, L, *terms::CohesionJkr::flags(h), nr, terms::CohesionJkr::warm_start(h));
  } else {
    active = g.delta > 0;
    if (active) nr = terms::NormalHertz::normal(g, L);
  }
  if (!active) {
    detail::clear_history(h);
    return;
  }
  out.touching = true;
  double fd = terms::DampingTsuji::normal(g, L, nr);
  if (!L.jkr && nr.f_elastic + fd < 0) fd = -nr.f_elastic;   // no tension without adhesion
  detail::tangential_and_rolling(g, L, h, nr, fd, out);
}

}  // namespace dem
