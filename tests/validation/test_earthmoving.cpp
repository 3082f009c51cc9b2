// Closed-form checks of the analytical draft (validation/earthmoving.hpp): Rankine and Coulomb
// passive states, the wedge's own equilibrium, the minimum over the failure plane, the scaling
// of each term, the narrow-tool crescents against the wide blade, and input validation.
#include "validation/earthmoving.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

using namespace trench::validation;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double kp_rankine(double phi_deg) {
  const double t = std::tan((45.0 + phi_deg / 2.0) * kDeg);
  return t * t;
}

// Coulomb's passive coefficient for a vertical wall, horizontal ground, wall friction delta.
double kp_coulomb(double phi_deg, double delta_deg) {
  const double phi = phi_deg * kDeg, delta = delta_deg * kDeg;
  const double s = std::sqrt(std::sin(phi + delta) * std::sin(phi) / std::cos(delta));
  return std::cos(phi) * std::cos(phi) / (std::cos(delta) * (1.0 - s) * (1.0 - s));
}

EarthmovingInput sample() {
  // The trench shovel's numbers (width 0.245 m, depth 0.18 m, rake 30 deg, loam-like soil).
  EarthmovingInput in;
  in.width_m = 0.245;
  in.depth_m = 0.18;
  in.rake_deg = 30.0;
  in.unit_weight_N_m3 = 1810.0 * 9.81;
  in.cohesion_Pa = 20e3;
  in.friction_deg = 30.0;
  in.tool_friction_deg = 22.0;
  return in;
}

EarthmovingInput vertical_smooth(double phi_deg) {
  EarthmovingInput in;
  in.width_m = 1.0;
  in.depth_m = 0.3;
  in.rake_deg = 90.0;
  in.unit_weight_N_m3 = 18000.0;
  in.friction_deg = phi_deg;
  return in;
}

// P from the wedge's two equilibrium equations solved directly (not through the N-factors).
// Returns {P, R}.
std::pair<double, double> wedge_equilibrium(const EarthmovingInput& in, double beta_deg) {
  const double a = in.rake_deg * kDeg, b = beta_deg * kDeg, phi = in.friction_deg * kDeg,
               delta = in.tool_friction_deg * kDeg, d = in.depth_m, w = in.width_m;
  const double cot_a = std::cos(a) / std::sin(a), cot_b = std::cos(b) / std::sin(b);
  const double W = in.unit_weight_N_m3 * w * d * d * (cot_a + cot_b) / 2.0;
  const double Q = in.surcharge_Pa * w * d * (cot_a + cot_b);
  const double C = in.cohesion_Pa * w * d / std::sin(b);
  const double Ca = in.adhesion_Pa * w * d / std::sin(a);
  // x: P sin(a+delta) - R sin(b+phi) = C cos b - Ca cos a
  // y: P cos(a+delta) + R cos(b+phi) = W + Q + C sin b + Ca sin a
  const double a11 = std::sin(a + delta), a12 = -std::sin(b + phi), r1 = C * std::cos(b) - Ca * std::cos(a);
  const double a21 = std::cos(a + delta), a22 = std::cos(b + phi), r2 = W + Q + C * std::sin(b) + Ca * std::sin(a);
  const double det = a11 * a22 - a12 * a21;
  return {(r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det};
}

}  // namespace

TEST_CASE("earthmoving: smooth vertical wall in sand is Rankine's passive state", "[earthmoving]") {
  for (double phi : {10.0, 20.0, 30.0, 40.0}) {
    CAPTURE(phi);
    const EarthmovingInput in = vertical_smooth(phi);
    const EarthmovingResult r = mckyes_2d(in);
    const double kp = kp_rankine(phi);
    CHECK(r.beta_deg == Approx(45.0 - phi / 2.0).margin(1e-5));
    CHECK(r.N_gamma == Approx(kp / 2.0).epsilon(1e-10));
    CHECK(r.N_q == Approx(kp).epsilon(1e-10));
    CHECK(r.N_c == Approx(2.0 * std::sqrt(kp)).epsilon(1e-10));
    const double rankine = 0.5 * in.unit_weight_N_m3 * in.depth_m * in.depth_m * kp * in.width_m;
    CHECK(r.total_N == Approx(rankine).epsilon(1e-10));
    CHECK(r.draft_N == Approx(rankine).epsilon(1e-10));  // P is horizontal on a smooth vertical wall
    CHECK(std::abs(r.vertical_N) < 1e-9 * rankine);
    CHECK(r.rupture_distance_m == Approx(in.depth_m / std::tan(r.beta_deg * kDeg)).epsilon(1e-12));
  }
  // With cohesion and surcharge too, every factor has its minimum at the same beta on a smooth
  // vertical wall, so the whole Rankine pressure integral is recovered.
  EarthmovingInput in = vertical_smooth(25.0);
  in.cohesion_Pa = 8e3;
  in.surcharge_Pa = 3e3;
  const EarthmovingResult r = mckyes_2d(in);
  const double kp = kp_rankine(25.0), d = in.depth_m;
  CHECK(r.beta_deg == Approx(45.0 - 12.5).margin(1e-5));
  CHECK(r.total_N == Approx(0.5 * in.unit_weight_N_m3 * d * d * kp + 2.0 * in.cohesion_Pa * d * std::sqrt(kp) +
                            in.surcharge_Pa * d * kp)
                         .epsilon(1e-10));
}

TEST_CASE("earthmoving: purely cohesive soil on a smooth vertical blade gives N_c = 2 at 45 deg", "[earthmoving]") {
  EarthmovingInput in = vertical_smooth(0.0);
  in.cohesion_Pa = 15e3;
  in.surcharge_Pa = 2e3;
  const EarthmovingResult r = mckyes_2d(in);
  CHECK(r.beta_deg == Approx(45.0).margin(1e-5));
  CHECK(r.N_c == Approx(2.0).epsilon(1e-10));
  CHECK(r.N_q == Approx(1.0).epsilon(1e-10));      // K_p = 1 at phi = 0
  CHECK(r.N_gamma == Approx(0.5).epsilon(1e-10));  // independent of beta at phi = 0
  const double d = in.depth_m;
  CHECK(r.draft_N ==
        Approx((0.5 * in.unit_weight_N_m3 * d * d + 2.0 * in.cohesion_Pa * d + in.surcharge_Pa * d) * in.width_m)
            .epsilon(1e-10));
}

TEST_CASE("earthmoving: Coulomb's passive thrust on a rough vertical wall", "[earthmoving]") {
  // The planar wedge on a vertical wall with wall friction delta is Coulomb's (1776) passive
  // construction: P = gamma d^2 K_p / 2 at delta to the normal, K_p as in kp_coulomb().
  // Printed value: K_p = 6.105 for phi = 30, delta = 20 deg (Coulomb K_p table for a vertical wall
  // and horizontal backfill, B. M. Das, Principles of Geotechnical Engineering).
  CHECK(kp_coulomb(30.0, 20.0) == Approx(6.105).margin(5e-4));
  for (auto [phi, delta] : {std::pair{30.0, 20.0}, {30.0, 10.0}, {35.0, 17.5}, {25.0, 25.0}, {40.0, 5.0}}) {
    CAPTURE(phi, delta);
    EarthmovingInput in = vertical_smooth(phi);
    in.tool_friction_deg = delta;
    const EarthmovingResult r = mckyes_2d(in);
    const double kp = kp_coulomb(phi, delta);
    CHECK(2.0 * r.N_gamma == Approx(kp).epsilon(1e-9));
    const double P = 0.5 * in.unit_weight_N_m3 * in.depth_m * in.depth_m * kp * in.width_m;
    CHECK(r.draft_N == Approx(P * std::cos(delta * kDeg)).epsilon(1e-9));
    CHECK(r.vertical_N == Approx(-P * std::sin(delta * kDeg)).epsilon(1e-9));  // soil pushes a vertical wall up
  }
  CHECK(2.0 * mckyes_2d([] {
          EarthmovingInput in = vertical_smooth(30.0);
          in.tool_friction_deg = 20.0;
          return in;
        }())
                  .N_gamma ==
        Approx(6.105).margin(5e-4));
}

TEST_CASE("earthmoving: the N-factors solve the wedge's own equilibrium", "[earthmoving]") {
  EarthmovingInput in = sample();
  in.adhesion_Pa = 6e3;
  in.surcharge_Pa = 1.5e3;
  for (double beta : {15.0, 30.0, 47.0, 60.0, 85.0}) {
    CAPTURE(beta);
    const EarthmovingResult r = mckyes_2d_at(in, beta);
    const auto [P, R] = wedge_equilibrium(in, beta);
    CHECK(r.total_N == Approx(P).epsilon(1e-12));
    const double a = in.rake_deg * kDeg, ad = (in.rake_deg + in.tool_friction_deg) * kDeg;
    const double face = in.adhesion_Pa * in.depth_m * in.width_m / std::sin(a);  // adhesion force on the face
    CHECK(r.draft_N == Approx(P * std::sin(ad) + face * std::cos(a)).epsilon(1e-12));
    CHECK(r.vertical_N == Approx(P * std::cos(ad) - face * std::sin(a)).epsilon(1e-12));
  }
  // At the least-force plane the undisturbed soil pushes on the wedge (R > 0); away from it R can
  // be a tension (it is at beta = 15 deg here), which the minimum never picks.
  const EarthmovingResult best = mckyes_2d(in);
  CHECK(wedge_equilibrium(in, best.beta_deg).second > 0.0);
  CHECK(wedge_equilibrium(in, 15.0).second < 0.0);
}

TEST_CASE("earthmoving: the chosen failure plane minimises the wedge force", "[earthmoving]") {
  EarthmovingInput soft = sample();
  soft.adhesion_Pa = 4e3;
  soft.surcharge_Pa = 1e3;
  EarthmovingInput vertical = vertical_smooth(33.0);
  vertical.tool_friction_deg = 20.0;
  vertical.cohesion_Pa = 5e3;
  EarthmovingInput steep_limit = sample();  // alpha + delta + phi = 150: beta < 30 deg
  steep_limit.rake_deg = 80.0;
  steep_limit.tool_friction_deg = 35.0;
  steep_limit.friction_deg = 35.0;
  for (const EarthmovingInput& in : {sample(), soft, vertical, steep_limit}) {
    for (bool three_d : {false, true}) {
      CAPTURE(in.rake_deg, in.friction_deg, in.tool_friction_deg, three_d);
      const EarthmovingResult r = three_d ? mckyes_ali_3d(in) : mckyes_2d(in);
      auto at = [&](double b) { return three_d ? mckyes_ali_3d_at(in, b) : mckyes_2d_at(in, b); };
      CHECK(at(r.beta_deg).total_N == Approx(r.total_N).epsilon(1e-14));
      CHECK(at(r.beta_deg - 1.0).total_N > r.total_N);
      if (r.beta_deg + 1.0 < max_failure_angle_deg(in)) CHECK(at(r.beta_deg + 1.0).total_N > r.total_N);
      // and no point of a fine independent grid does better
      const double hi = max_failure_angle_deg(in);
      double grid_min = std::numeric_limits<double>::infinity();
      for (int i = 1; i < 20000; ++i) grid_min = std::min(grid_min, at(hi * i / 20000.0).total_N);
      CHECK(r.total_N <= grid_min * (1.0 + 1e-12));
      CHECK(r.beta_deg > 0.0);
      CHECK(r.beta_deg < hi);
    }
  }
}

TEST_CASE("earthmoving: each term scales as the equation says", "[earthmoving]") {
  // Cohesionless, no surcharge: beta does not depend on depth, so the force is exactly
  // quadratic in depth (2D) and linear in width.
  EarthmovingInput sand = sample();
  sand.cohesion_Pa = 0.0;
  const EarthmovingResult base = mckyes_2d(sand);
  EarthmovingInput deeper = sand;
  deeper.depth_m *= 2.0;
  CHECK(mckyes_2d(deeper).beta_deg == Approx(base.beta_deg).margin(1e-6));
  CHECK(mckyes_2d(deeper).draft_N == Approx(4.0 * base.draft_N).epsilon(1e-10));
  EarthmovingInput wider = sand;
  wider.width_m *= 3.0;
  CHECK(mckyes_2d(wider).draft_N == Approx(3.0 * base.draft_N).epsilon(1e-10));
  CHECK(mckyes_2d([&] {
          EarthmovingInput heavier = sand;
          heavier.unit_weight_N_m3 *= 1.7;
          return heavier;
        }())
            .draft_N == Approx(1.7 * base.draft_N).epsilon(1e-10));
  // 3D, cohesionless: scaling depth and width together (r/w unchanged) scales the force by 8.
  EarthmovingInput both = sand;
  both.depth_m *= 2.0;
  both.width_m *= 2.0;
  CHECK(mckyes_ali_3d(both).draft_N == Approx(8.0 * mckyes_ali_3d(sand).draft_N).epsilon(1e-10));
  CHECK(mckyes_ali_3d(both).beta_deg == Approx(mckyes_ali_3d(sand).beta_deg).margin(1e-6));

  // At a fixed failure plane, P is affine in c (slope d N_c w), q (d N_q w), gamma (d^2 N_gamma w).
  const EarthmovingInput in = sample();
  const double beta = 40.0, d = in.depth_m, w = in.width_m;
  for (bool three_d : {false, true}) {
    CAPTURE(three_d);
    auto at = [&](const EarthmovingInput& x) { return three_d ? mckyes_ali_3d_at(x, beta) : mckyes_2d_at(x, beta); };
    const EarthmovingResult r0 = at(in);
    EarthmovingInput c2 = in;
    c2.cohesion_Pa += 10e3;
    CHECK(at(c2).total_N - r0.total_N == Approx(10e3 * d * r0.N_c * w).epsilon(1e-10));
    EarthmovingInput q2 = in;
    q2.surcharge_Pa += 4e3;
    CHECK(at(q2).total_N - r0.total_N == Approx(4e3 * d * r0.N_q * w).epsilon(1e-10));
    EarthmovingInput g2 = in;
    g2.unit_weight_N_m3 *= 2.0;
    CHECK(at(g2).total_N - r0.total_N == Approx(in.unit_weight_N_m3 * d * d * r0.N_gamma * w).epsilon(1e-10));
  }

  // At the minimum the draft grows strictly with cohesion, friction and depth.
  for (bool three_d : {false, true}) {
    CAPTURE(three_d);
    auto draft = [&](const EarthmovingInput& x) { return (three_d ? mckyes_ali_3d(x) : mckyes_2d(x)).draft_N; };
    double last = 0.0;
    for (double c : {0.0, 5e3, 10e3, 20e3, 40e3}) {
      EarthmovingInput x = in;
      x.cohesion_Pa = c;
      const double h = draft(x);
      CHECK(h > last);
      last = h;
    }
    last = 0.0;
    for (double phi : {0.0, 10.0, 20.0, 30.0, 40.0}) {
      EarthmovingInput x = in;
      x.friction_deg = phi;
      const double h = draft(x);
      CHECK(h > last);
      last = h;
    }
    last = 0.0;
    for (double depth : {0.05, 0.1, 0.18, 0.3}) {
      EarthmovingInput x = in;
      x.depth_m = depth;
      const double h = draft(x);
      CHECK(h > last);
      last = h;
    }
  }
}

TEST_CASE("earthmoving: the narrow tool's crescents add to the wide blade and vanish for wide tools", "[earthmoving]") {
  // Factors at a fixed plane follow the McKyes & Ali forms with cos(rho) = cot a / (cot a + cot b).
  const EarthmovingInput in = sample();
  const double beta = 50.0;
  const EarthmovingResult r2 = mckyes_2d_at(in, beta), r3 = mckyes_ali_3d_at(in, beta);
  const double cot_a = 1.0 / std::tan(in.rake_deg * kDeg), cot_b = 1.0 / std::tan(beta * kDeg);
  const double r = in.depth_m * (cot_a + cot_b), rho = std::acos(cot_a / (cot_a + cot_b));
  CHECK(r3.rupture_distance_m == Approx(r).epsilon(1e-12));
  CHECK(r3.crescent_angle_deg == Approx(rho / kDeg).epsilon(1e-12));
  CHECK(r3.N_gamma == Approx(r2.N_gamma * (1.0 + 2.0 * r * std::sin(rho) / (3.0 * in.width_m))).epsilon(1e-12));
  CHECK(r3.N_c == Approx(r2.N_c * (1.0 + r * std::sin(rho) / in.width_m)).epsilon(1e-12));
  CHECK(r3.N_q == Approx(r2.N_q * (1.0 + r * std::sin(rho) / in.width_m)).epsilon(1e-12));
  CHECK(r3.N_ca == Approx(r2.N_ca).epsilon(1e-12));
  CHECK(r3.disturbed_width_m == Approx(in.width_m + 2.0 * r * std::sin(rho)).epsilon(1e-12));
  CHECK(r2.crescent_angle_deg == 0.0);
  CHECK(r2.disturbed_width_m == in.width_m);

  // A vertical tine's crescents are half discs: rho = 90 deg, disturbed width w + 2 r.
  const EarthmovingResult v = mckyes_ali_3d(vertical_smooth(30.0));
  CHECK(v.crescent_angle_deg == Approx(90.0).margin(1e-9));
  CHECK(v.disturbed_width_m == Approx(1.0 + 2.0 * v.rupture_distance_m).epsilon(1e-12));

  // 3D >= 2D for every width; the excess fraction falls with width and vanishes for a wide tool.
  EarthmovingInput x = sample();
  x.adhesion_Pa = 3e3;
  double last_excess = std::numeric_limits<double>::infinity();
  for (double w : {0.02, 0.05, 0.245, 1.0, 5.0, 50.0, 1000.0}) {
    CAPTURE(w);
    x.width_m = w;
    const EarthmovingResult a = mckyes_2d(x), b = mckyes_ali_3d(x);
    CHECK(b.draft_N >= a.draft_N);
    CHECK(b.total_N >= a.total_N);
    const double excess = b.draft_N / a.draft_N - 1.0;
    CHECK(excess <= last_excess * (1.0 + 1e-12));
    last_excess = excess;
  }
  CHECK(last_excess < 1e-3);
  CHECK(last_excess > 0.0);
  CHECK(mckyes_ali_3d(x).beta_deg == Approx(mckyes_2d(x).beta_deg).margin(0.1));
  CHECK(mckyes_ali_3d(x).model == "mckyes_ali_3d");
  CHECK(mckyes_2d(x).model == "mckyes_2d");
}

TEST_CASE("earthmoving: bad input is refused with the field named", "[earthmoving]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto refuses = [](EarthmovingInput in, const std::string& field) {
    CAPTURE(field);
    CHECK_THROWS_AS(mckyes_2d(in), std::invalid_argument);
    CHECK_THROWS_WITH(mckyes_2d(in), Catch::Contains("EarthmovingInput." + field));
    CHECK_THROWS_WITH(mckyes_ali_3d(in), Catch::Contains("EarthmovingInput." + field));
  };
  auto with = [](auto edit) {
    EarthmovingInput in = sample();
    edit(in);
    return in;
  };
  refuses(with([&](auto& i) { i.width_m = nan; }), "width_m");
  refuses(with([](auto& i) { i.width_m = 0.0; }), "width_m");
  refuses(with([](auto& i) { i.depth_m = -0.1; }), "depth_m");
  refuses(with([](auto& i) { i.depth_m = std::numeric_limits<double>::infinity(); }), "depth_m");
  refuses(with([](auto& i) { i.rake_deg = 0.0; }), "rake_deg");
  refuses(with([](auto& i) { i.rake_deg = 95.0; }), "rake_deg");
  refuses(with([&](auto& i) { i.rake_deg = nan; }), "rake_deg");
  refuses(with([](auto& i) { i.unit_weight_N_m3 = 0.0; }), "unit_weight_N_m3");
  refuses(with([](auto& i) { i.cohesion_Pa = -1.0; }), "cohesion_Pa");
  refuses(with([](auto& i) { i.adhesion_Pa = -1.0; }), "adhesion_Pa");
  refuses(with([](auto& i) { i.friction_deg = 90.0; }), "friction_deg");
  refuses(with([](auto& i) { i.friction_deg = -1.0; }), "friction_deg");
  refuses(with([&](auto& i) { i.tool_friction_deg = nan; }), "tool_friction_deg");
  refuses(with([](auto& i) { i.tool_friction_deg = 90.0; }), "tool_friction_deg");
  refuses(with([&](auto& i) { i.surcharge_Pa = nan; }), "surcharge_Pa");
  refuses(with([](auto& i) { i.surcharge_Pa = -5.0; }), "surcharge_Pa");
  // alpha + delta + phi >= 180: no failure plane with D > 0
  refuses(with([](auto& i) {
            i.rake_deg = 90.0;
            i.tool_friction_deg = 45.0;
            i.friction_deg = 45.0;
          }),
          "rake_deg + tool_friction_deg + friction_deg");
  CHECK_THROWS_WITH(mckyes_2d(with([](auto& i) { i.width_m = 0.0; })), Catch::Contains("expected a value > 0"));
  CHECK_THROWS_WITH(mckyes_2d(with([](auto& i) { i.rake_deg = 95.0; })), Catch::Contains("(0, 90]"));
  // a failure plane outside the admissible interval
  CHECK_THROWS_WITH(mckyes_2d_at(sample(), 0.0), Catch::Contains("beta_deg"));
  CHECK_THROWS_WITH(mckyes_2d_at(sample(), 95.0), Catch::Contains("beta_deg"));
  EarthmovingInput steep = sample();
  steep.rake_deg = 80.0;
  steep.tool_friction_deg = 35.0;
  steep.friction_deg = 35.0;
  CHECK(max_failure_angle_deg(steep) == Approx(30.0));
  CHECK_THROWS_WITH(mckyes_ali_3d_at(steep, 30.0), Catch::Contains("beta_deg"));
  CHECK_NOTHROW(mckyes_ali_3d_at(steep, 29.0));
  CHECK_NOTHROW(mckyes_2d_at(sample(), 90.0));  // a vertical failure plane is admissible here
}

TEST_CASE("earthmoving: the formula text names the equations, the convention and the sources", "[earthmoving]") {
  const std::string md = earthmoving_formula_markdown();
  for (const char* s : {"N_\\gamma", "N_{ca}", "\\cos\\rho", "c_a d\\,w\\cot\\alpha", "Reece", "McKyes & Ali",
                        "Soil Cutting and Tillage", "180^\\circ"}) {
    CAPTURE(s);
    CHECK(md.find(s) != std::string::npos);
  }
}

TEST_CASE("earthmoving: a very narrow inclined tool can take the crescent-free vertical plane", "[earthmoving]") {
  // The crescents' arc (radius r about the top of the face) ends abreast of the tip, so
  // cos(rho) = cot a / (cot a + cot b) -> 1 as beta -> 90 deg: a vertical failure plane has no
  // crescents. For a narrow enough inclined tool that plane gives the least force and the
  // McKyes & Ali model returns the 2D wedge at beta = 90 deg (an artefact of the construction,
  // documented in earthmoving.hpp). A vertical tool keeps rho = 90 deg and has no such plane.
  EarthmovingInput in = sample();
  in.width_m = 0.02;
  const EarthmovingResult r = mckyes_ali_3d(in);
  CHECK(r.beta_deg == Approx(90.0).margin(1e-6));
  CHECK(r.crescent_angle_deg == Approx(0.0).margin(1e-6));
  CHECK(r.draft_N == Approx(mckyes_2d_at(in, 90.0).draft_N).epsilon(1e-9));
  CHECK(r.draft_N > mckyes_2d(in).draft_N);
  in.width_m = sample().width_m;  // the trench shovel's width: an interior minimum with crescents
  const EarthmovingResult s = mckyes_ali_3d(in);
  CHECK(s.beta_deg < 80.0);
  CHECK(s.crescent_angle_deg > 30.0);
}

TEST_CASE("earthmoving: the envelope through one shear point that gives a target draft", "[earthmoving]") {
  EarthmovingInput base = sample();
  const double sigma = 100e3, tau = 66e3;
  SECTION("the found envelope passes through the point and reproduces the target draft") {
    // a target between the family's ends: the draft of a known envelope on the line
    EarthmovingInput known = base;
    known.friction_deg = 20.0;
    known.cohesion_Pa = tau - sigma * std::tan(20.0 * kDeg);
    const double target = mckyes_2d(known).draft_N;
    const EnvelopeForDraft e = envelope_for_draft(base, sigma, tau, target, false);
    REQUIRE(e.found);
    CHECK(e.friction_deg == Approx(20.0).epsilon(1e-6));
    CHECK(e.cohesion_Pa == Approx(tau - sigma * std::tan(e.friction_deg * kDeg)).epsilon(1e-12));
    CHECK(e.result.draft_N == Approx(target).epsilon(1e-8));
    // the draft falls along the family: phi = 0 (all cohesion) above, c = 0 (all friction) below
    CHECK(e.draft_at_zero_friction_N > target);
    CHECK(e.draft_at_zero_cohesion_N < target);
    // the 3D equation needs a weaker envelope (more friction, less cohesion) for the same draft
    const EnvelopeForDraft e3 = envelope_for_draft(base, sigma, tau, target, true);
    REQUIRE(e3.found);
    CHECK(e3.friction_deg > e.friction_deg);
    CHECK(e3.result.draft_N == Approx(target).epsilon(1e-8));
  }
  SECTION("a target outside the family is reported, not invented") {
    const EnvelopeForDraft hi = envelope_for_draft(base, sigma, tau, 1e7, false);
    CHECK_FALSE(hi.found);
    CHECK(hi.why.find("outside") != std::string::npos);
    const EnvelopeForDraft lo = envelope_for_draft(base, sigma, tau, 1.0, false);
    CHECK_FALSE(lo.found);
    CHECK(lo.draft_at_zero_cohesion_N > 1.0);
  }
  SECTION("bad arguments name themselves") {
    CHECK_THROWS_WITH(envelope_for_draft(base, 0.0, tau, 1000.0, false), Catch::Contains("sigma_ref_Pa"));
    CHECK_THROWS_WITH(envelope_for_draft(base, sigma, std::nan(""), 1000.0, false), Catch::Contains("tau_ref_Pa"));
    CHECK_THROWS_WITH(envelope_for_draft(base, sigma, tau, -1.0, false), Catch::Contains("target_draft_N"));
  }
}
