#pragma once
// Periodic boundaries (issue #19 §1). Along a periodic axis k the domain is the interval
// [lo_k, hi_k) repeated with period L_k = hi_k - lo_k: a particle that leaves through hi_k comes
// back through lo_k, and two particles interact through their nearest images (the minimum-image
// convention, Allen & Tildesley, Computer Simulation of Liquids, 2nd ed. 2017, §1.5.2).
//  - positions are wrapped into [lo, hi) at every neighbour rebuild (between rebuilds a particle
//    may stand up to half the skin outside; the minimum image covers that);
//  - a pair's separation is always taken as min_image(x_i - x_j), in the pair loop, the neighbour
//    search, bond formation and bond forces, so contact and bond histories are unaffected by a wrap;
//  - L_k must be at least twice (the largest cut-off 2 r_max + adhesion margin + skin), so that no
//    particle meets two images of another; walls must be invariant along periodic axes (a plane
//    whose normal is perpendicular to them, a cylinder whose axis is parallel to them).
#include <array>
#include <cmath>
#include <string>

#include "dem/particles.hpp"

namespace dem {

struct PeriodicBox {
  std::array<bool, 3> axis{false, false, false};
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();   // m; only the periodic axes' entries are used

  bool any() const { return axis[0] || axis[1] || axis[2]; }
  double length(int k) const { return hi[k] - lo[k]; }

  // The separation d = x_i - x_j replaced by that of the nearest images.
  Vec3 min_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k)
      if (axis[k]) {
        const double L = hi[k] - lo[k];
        d[k] -= L * std::nearbyint(d[k] / L);
      }
    return d;
  }
  // x moved into [lo, hi) along the periodic axes (exactly representable shifts by whole periods).
  Vec3 wrap(Vec3 x) const {
    for (int k = 0; k < 3; ++k)
      if (axis[k]) {
        const double L = hi[k] - lo[k];
        if (x[k] < lo[k] || x[k] >= hi[k]) {
          x[k] -= L * std::floor((x[k] - lo[k]) / L);
          if (x[k] >= hi[k]) x[k] = lo[k];   // round-off at the upper bound
        }
      }
    return x;
  }
  bool inside(const Vec3& x) const {
    for (int k = 0; k < 3; ++k)
      if (axis[k] && !(x[k] >= lo[k] && x[k] < hi[k])) return false;
    return true;
  }
  // "y", "x, z", ... for messages.
  std::string axes_text() const {
    std::string s;
    const char* names[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k)
      if (axis[k]) s += (s.empty() ? "" : ", ") + std::string(names[k]);
    return s;
  }
};

}  // namespace dem
