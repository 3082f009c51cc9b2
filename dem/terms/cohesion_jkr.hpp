#pragma once
// Slot: cohesion.  Model: jkr (EDEM's JKR V2: adhesion down to a negative overlap).
// It supersedes the Hertz normal force of its contact (JKR reduces to Hertz for gamma -> 0).
// Source: Johnson, Kendall & Roberts (1971); the paper's Eq. (1)–(2) and DESIGN.md §5.
//   gamma = surface energy [J/m^2], work of adhesion w = 2 gamma.
//   delta = a^2/R* - sqrt(2 pi w a / E*) = a^2/R* - 2 sqrt(pi gamma a / E*)         [m]
//   F     = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^(3/2)                           [N]
//   pull-off force f_c = 3 pi gamma R*,   separation at delta_c = -(27 pi^2 R* gamma^2 / (16 E*^2))^(1/3)
// The contact forms at delta >= 0 on approach and holds, with hysteresis, while delta > -delta_c.
// The contact radius is solved from the delta(a) relation by Newton's method on s = sqrt(a)
// (f(s) = s^4/R - c s - delta, c = 2 sqrt(pi gamma / E*)), which is convex for s > 0, started
// from a point where f >= 0 so that it converges monotonically to the stable branch; no table.
// Friction and rolling are limited by |F + 2 f_c| (Thornton & Yin 1991), which is >= 0 on the
// stable branch.
// Parameters: gamma [J/m^2] (pair), E* [Pa].  History: flags bit 0 (adhesive contact established).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/contact_geometry.hpp"
#include "dem/material.hpp"

namespace dem::terms {

struct CohesionJkr {
  static constexpr unsigned char kEstablished = 1;

  static double pull_off_force(double R, double gamma) { return 3.0 * std::numbers::pi * gamma * R; }
  // Magnitude of the critical negative overlap.
  static double critical_overlap(double R, double gamma, double E_star) {
    const double pi2 = std::numbers::pi * std::numbers::pi;
    return std::cbrt(27.0 * pi2 * R * gamma * gamma / (16.0 * E_star * E_star));
  }
  // Contact radius on the stable branch for an overlap delta >= -delta_c.
  static double contact_radius(double delta, double R, double gamma, double E_star) {
    const double c = 2.0 * std::sqrt(std::numbers::pi * gamma / E_star);
    const double s_min = std::cbrt(c * R / 4.0);    // f'(s) = 0: end of the stable branch
    double s = std::sqrt(std::sqrt(R * std::max(delta, 0.0))) + std::cbrt(c * R);  // f(s) >= 0
    for (int it = 0; it < 60; ++it) {
      const double s3 = s * s * s;
      const double f = s3 * s / R - c * s - delta;
      const double fp = 4.0 * s3 / R - c;
      if (fp <= 0) break;
      const double ds = f / fp;
      s -= ds;
      if (s < s_min) { s = s_min; break; }
      if (std::abs(ds) <= 1e-15 * s) break;
    }
    return s * s;
  }
  static double force(double a, double R, double gamma, double E_star) {
    return 4.0 * E_star * a * a * a / (3.0 * R) - 4.0 * std::sqrt(std::numbers::pi * gamma * E_star) * a * std::sqrt(a);
  }

  // Newton solve on the stable branch with the pair's constants; cbrt_R = R^(1/3).
  // Stops at a relative step of 1e-13 (the tests check the inverse to 1e-10).
  static double contact_radius_fast(double delta, double R, double cbrt_R, const ContactLaw& L) {
    const double c = L.jkr_c;
    const double s_min = L.jkr_cbrt_c * cbrt_R * 0.6299605249474366;   // (cR/4)^(1/3)
    double s = std::sqrt(std::sqrt(R * std::max(delta, 0.0))) + L.jkr_cbrt_c * cbrt_R;   // f(s) >= 0
    const double invR = 1.0 / R;
    for (int it = 0; it < 60; ++it) {
      const double s3 = s * s * s;
      const double f = s3 * s * invR - c * s - delta;
      const double fp = 4.0 * s3 * invR - c;
      if (fp <= 0) break;
      const double ds = f / fp;
      s -= ds;
      if (s < s_min) { s = s_min; break; }
      if (std::abs(ds) <= 1e-13 * s) break;
    }
    return s * s;
  }

  // Returns true when the adhesive contact is active, filling the normal result.
  static bool normal(const ContactGeometry& g, const ContactLaw& L, unsigned char& flags, NormalResult& r) {
    const double cbrt_R = std::cbrt(g.R);
    const double dc = L.jkr_dc * cbrt_R;
    if (g.delta >= 0) flags |= kEstablished;
    else if (!(flags & kEstablished) || g.delta <= -dc) {
      flags &= static_cast<unsigned char>(~kEstablished);
      r = NormalResult{};
      return false;
    }
    r.a = contact_radius_fast(g.delta, g.R, cbrt_R, L);
    r.f_elastic = 4.0 * L.E_star * r.a * r.a * r.a / (3.0 * g.R) - L.jkr_f * r.a * std::sqrt(r.a);
    r.S_n = 2.0 * L.E_star * r.a;
    r.friction_load = std::max(0.0, r.f_elastic + 2.0 * pull_off_force(g.R, L.gamma));
    return true;
  }
};

}  // namespace dem::terms
