#pragma once
// Slot: cohesion.  Model: jkr (EDEM's JKR V2: adhesion down to a negative overlap).
// It supersedes the Hertz normal force of its contact (JKR reduces to Hertz for gamma -> 0).
// Source: Johnson, Kendall & Roberts (1971); the paper's Eq. (1)–(2) and DESIGN.md §5.
//   gamma = surface energy [J/m^2], work of adhesion w = 2 gamma.
//   delta = a^2/R* - sqrt(2 pi w a / E*) = a^2/R* - 2 sqrt(pi gamma a / E*)         [m]
//   F     = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^(3/2)                           [N]
//   pull-off force f_c = 3 pi gamma R*,   separation at delta_c = -(27 pi^2 R* gamma^2 / (16 E*^2))^(1/3)
// The contact forms at delta >= 0 on approach and holds, with hysteresis, while delta > -delta_c.
// The contact radius comes from the delta(a) relation written for s = sqrt(a):
//   f(s) = s^4 - (R c) s - R delta = 0,   c = 2 sqrt(pi gamma / E*),
// a depressed quartic. The contact kernel solves it in closed form (Ferrari's method, derived in
// contact_radius_closed below: one cube root, three square roots, no iteration, no table); the
// reference solve (contact_radius) is Newton's method on the convex f, started where f >= 0 so
// that it converges monotonically to the stable branch. The tests hold the two together.
// Friction and rolling are limited by |F + 2 f_c| (Thornton & Yin 1991), which is >= 0 on the
// stable branch.
// Parameters: gamma [J/m^2] (pair), E* [Pa].  History: flags (byte; bit 0: adhesive contact
// established) and jkr_s (float, m^0.5: sqrt of the last step's contact radius, 0 = none; the warm
// start of the contact-radius solve, kept by the pair list only: stored as a float, a start needs no
// more and the rounding is part of the trajectory).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/contact_geometry.hpp"
#include "dem/fast_math.hpp"
#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

struct CohesionJkr {
  static constexpr unsigned char kEstablished = 1;

  // its history slots (null where the term cannot act; the warm start also where the store keeps none)
  static unsigned char* flags(const ContactHistory& h) { return h.get<unsigned char>(HistoryKey::flags); }
  static float* warm_start(const ContactHistory& h) { return h.get<float>(HistoryKey::jkr_s); }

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

  // Closed-form stable root of s^4 + p s + q = 0 with p = -R c < 0, q = -R delta (Ferrari):
  //   (s^2 + m)^2 = 2 m s^2 - p s + m^2 - q is a perfect square in s when m solves the resolvent
  //   cubic m^3 + P m + Q = 0,  P = -q = R delta,  Q = -p^2/8 = -(R c)^2/8.
  //   Its discriminant D = (Q/2)^2 + (P/3)^3 is >= 0 on the whole stable branch (D = 0 exactly at
  //   delta = -delta_c, the end of the branch), so Cardano gives the one real root
  //   m = u + v,  u = cbrt(-Q/2 + sqrt(D)),  v = -P/(3u),
  //   evaluated as m = -Q / (u^2 - u v + v^2) (u^3 + v^3 = -Q), which has no cancellation for
  //   large delta where u and -v nearly cancel. With k = sqrt(2m) the quartic factors into
  //   (s^2 - k s + m + p/(2k)) (s^2 + k s + m - p/(2k)); the larger root of the first factor is the
  //   stable branch:  s = (k + sqrt(2 R c / k - 2 m)) / 2,  a = s^2.
  // Accuracy: round-off of order 1e-15 relative, except within a hair of delta = -delta_c where the
  // two roots of the first factor merge (the square root's argument tends to 0).
  static double contact_radius_closed(double delta, double R, double c) {
    const double Rc = R * c;
    const double P = R * delta;
    const double mQ = 0.125 * Rc * Rc;                    // -Q
    const double inv_mQ = 8.0 / (Rc * Rc);
    const double D = std::max(0.0, 0.25 * mQ * mQ + P * P * P * (1.0 / 27.0));
    const double y = 0.5 * mQ + std::sqrt(D);
    const double r = inv_cbrt_positive(y);               // 1/u
    const double u = y * r * r;
    const double v = -P * (1.0 / 3.0) * r;
    const double W = u * u - u * v + v * v;              // m = mQ / W
    const double m = mQ / W;
    const double k = std::sqrt(2.0 * m);
    // 2 R c / k = R c k / m = R c k W / mQ
    const double s = 0.5 * (k + std::sqrt(std::max(0.0, Rc * k * W * inv_mQ - 2.0 * m)));
    return s * s;
  }

  // The same root tracked from the last step's s (the contact's history): Halley steps on f(s)
  // (cubic convergence; one division each), s <- s - 2 f f' / (2 f'^2 - f f''), f' = 4 s^3 - R c,
  // f'' = 12 s^2. Accepted after the step whose correction |ds| <= 2e-4 s (Halley's error after a
  // step is of order the cube of the one before: below 1e-11 relative then; the tests hold the
  // tracked solve to the closed form within 1e-10); at most two steps, and only away from the end of the branch
  // (4 s^3 >= 2 R c, where f' is not small); otherwise, or without a history (s = 0), the closed
  // form. s (a float: it is only a start) is updated in place.
  static double contact_radius_tracked(double delta, double R, double c, float& s) {
    const double Rc = R * c;
    if (s > 0) {
      double t = s;
      for (int it = 0; it < 2; ++it) {
        const double t2 = t * t, t3 = t2 * t;
        const double fp = 4.0 * t3 - Rc;
        if (!(fp >= 0.5 * 4.0 * t3)) break;          // 4 t^3 < 2 R c: near the branch end
        const double f = t3 * t - Rc * t - R * delta;
        const double ds = 2.0 * f * fp / (2.0 * fp * fp - f * 12.0 * t2);
        t -= ds;
        if (std::abs(ds) <= 2e-4 * t) {
          s = static_cast<float>(t);
          return t * t;
        }
      }
    }
    const double a = contact_radius_closed(delta, R, c);
    s = static_cast<float>(std::sqrt(a));
    return a;
  }

  // Returns true when the adhesive contact is active, filling the normal result. s_hint: the
  // contact's tracked sqrt(a) (may be null: closed form every step).
  static bool normal(const ContactGeometry& g, const ContactLaw& L, unsigned char& flags, NormalResult& r,
                     float* s_hint = nullptr) {
    if (g.delta >= 0) flags |= kEstablished;
    else if (!(flags & kEstablished) || -(g.delta * g.delta * g.delta) >= L.jkr_dc3 * g.R) {   // delta <= -delta_c
      flags &= static_cast<unsigned char>(~kEstablished);
      if (s_hint) *s_hint = 0.0f;
      r = NormalResult{};
      return false;
    }
    r.a = s_hint ? contact_radius_tracked(g.delta, g.R, L.jkr_c, *s_hint) : contact_radius_closed(g.delta, g.R, L.jkr_c);
    r.f_elastic = 4.0 * L.E_star * r.a * r.a * r.a / (3.0 * g.R) - L.jkr_f * r.a * std::sqrt(r.a);
    r.S_n = 2.0 * L.E_star * r.a;
    r.friction_load = std::max(0.0, r.f_elastic + 2.0 * pull_off_force(g.R, L.gamma));
    return true;
  }
};

inline constexpr ParamSpec kCohesionJkrParams[] = {
    {.key = "surface_energy", .unit = "J/m^2", .meaning = "surface energy gamma (work of adhesion 2 gamma)",
     .def = 0.0, .lo = {0.0, true}, .mix = Mix::Geometric,
     .get = [](const InteractionParams& p) { return p.surface_energy; },
     .set = [](InteractionParams& p, double v) { p.surface_energy = v; }},
};
inline constexpr HistorySlotDecl kCohesionJkrHistory[] = {
    {.key = HistoryKey::flags, .name = "flags", .type = HistoryType::Byte, .unit = "-",
     .meaning = "bit 0: adhesive contact established"},
    {.key = HistoryKey::jkr_s, .name = "jkr_s", .type = HistoryType::Float, .unit = "m^0.5",
     .meaning = "sqrt of the last step's contact radius (warm start of the solve; 0: none)", .warm_start = true,
     .nonnegative = true},
};
static_assert(kCohesionJkrHistory[0].type == history_type<unsigned char> &&   // flags()
              kCohesionJkrHistory[1].type == history_type<float>);           // warm_start()
inline constexpr TermDecl kCohesionJkr{"cohesion", "jkr", "dem/terms/cohesion_jkr.hpp", kCohesionJkrParams,
                                       kCohesionJkrHistory, {},
                                       "Johnson, Kendall & Roberts 1971; paper Eq. (1)-(2): f_c = 3 pi gamma R*, "
                                       "delta_c = (27 pi^2 R* gamma^2 / (16 E*^2))^(1/3)"};

}  // namespace dem::terms
