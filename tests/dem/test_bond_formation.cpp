// Bonding V2 (dem/bonds.hpp): where bonds form (the contact-radius rule, only where the pair's
// interaction enables them) and the per-bond spreads (split from test_bonds.cpp, issue #22).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "bond_fixtures.hpp"
#include "dem/bonds.hpp"
#include "dem/checkpoint.hpp"
#include "fixtures.hpp"

using namespace dem;
using namespace bond_fixtures;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;


TEST_CASE("bonds: formed exactly within the contact-radius rule, only where enabled", "[bonds]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a"), b = fixtures::add_mat(s, "b");
  auto ip = fixtures::frictionless(0.5);
  ip.bond = bond_params();
  ip.bond.contact_radius_factor = 1.08;
  s.materials.set_interaction(a, a, ip);
  s.materials.set_interaction(b, b, fixtures::frictionless(0.5));   // no bonds b-b
  auto ab = ip;
  ab.bond.contact_radius_factor = 1.03;
  s.materials.set_interaction(a, b, ab);
  lattice(s, 14, 12, 10, 0.5e-3, a, 3, 0.06, 0);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.x[i].x() > 6e-3) s.particles.material[i] = b;
  BondModel bm(s, 7);
  const std::size_t n = bm.form_bonds();
  REQUIRE(bm.form_bonds() == 0);   // once
  // brute force count of the pairs the rule admits
  std::size_t want = 0, want_ab = 0;
  const auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const int mi = p.material[i], mj = p.material[j];
      if (mi == b && mj == b) continue;
      const double f = mi == mj ? 1.08 : 1.03;
      if ((p.x[i] - p.x[j]).norm() <= (p.radius[i] + p.radius[j]) * f) {
        ++want;
        want_ab += mi != mj;
      }
    }
  INFO(n << " bonds formed, " << want << " pairs admitted by the rule (" << want_ab << " a-b)");
  REQUIRE(want > p.size());
  REQUIRE(want_ab > 0);
  REQUIRE(n == want);
  REQUIRE(bm.formed() == want);
  REQUIRE(bm.active() == want);
  double max_ratio = 0;
  std::size_t got_ab = 0;
  for (const Bond& bd : bm.bonds()) {
    const int mi = p.material[bd.ia], mj = p.material[bd.ib];
    REQUIRE(!(mi == b && mj == b));
    got_ab += mi != mj;
    const double f = mi == mj ? 1.08 : 1.03;
    const double ratio = (p.x[bd.ia] - p.x[bd.ib]).norm() / ((p.radius[bd.ia] + p.radius[bd.ib]) * f);
    max_ratio = std::max(max_ratio, ratio);
    REQUIRE(bd.a < bd.b);
    REQUIRE(p.id[bd.ia] == bd.a);
    REQUIRE_THAT(bd.coeffs.Rb, WithinRel(std::min(p.radius[bd.ia], p.radius[bd.ib]), 1e-15));
  }
  REQUIRE(got_ab == want_ab);
  REQUIRE(max_ratio <= 1.0);
  REQUIRE(max_ratio > 0.9);
  const auto per = bm.bonds_of_particle();
  std::size_t sum = 0;
  for (int c : per) sum += c;
  REQUIRE(sum == 2 * n);
  REQUIRE_THAT(bm.bonds_per_particle(), WithinRel(2.0 * n / p.size(), 1e-12));
}

TEST_CASE("bonds: per-bond spreads are uniform in +-spread and reproducible for a seed", "[bonds]") {
  auto make = [](Simulation& s, bool permute) {
    const int a = fixtures::add_mat(s, "a");
    auto ip = fixtures::frictionless(0.5);
    ip.bond = bond_params(1e9, 4e8, 2e5, 1e5);
    ip.bond.contact_radius_factor = 1.05;
    ip.bond.stiffness_spread = 0.2;
    ip.bond.strength_spread = 0.4;
    s.materials.set_interaction(a, a, ip);
    lattice(s, 10, 10, 6, 0.5e-3, a, 11, 0.02, 0);
    if (permute) {   // a different internal order must not change which bond gets which draw
      std::vector<Index> order(s.particles.size());
      for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(order.size() - 1 - k);
      s.particles.permute(order);
    }
  };
  Simulation s1, s2, s3;
  make(s1, false);
  make(s2, true);
  make(s3, false);
  BondModel b1(s1, 42), b2(s2, 42), b3(s3, 43);
  b1.form_bonds();
  b2.form_bonds();
  b3.form_bonds();
  REQUIRE(b1.formed() > 500);
  REQUIRE(b1.formed() == b2.formed());
  std::size_t differ = 0;
  double kmin = 9, kmax = 0, smin = 9, smax = 0, ksum = 0;
  for (std::size_t k = 0; k < b1.bonds().size(); ++k) {
    const Bond &x = b1.bonds()[k], &y = b2.bonds()[k], &z = b3.bonds()[k];
    REQUIRE(x.a == y.a);
    REQUIRE(x.b == y.b);
    REQUIRE(x.coeffs.Sn == y.coeffs.Sn);
    REQUIRE(x.coeffs.tau_max == y.coeffs.tau_max);
    differ += x.coeffs.Sn != z.coeffs.Sn;
    const double kf = x.coeffs.Sn / 1e9, sf = x.coeffs.sigma_max / 2e5;
    REQUIRE_THAT(x.coeffs.St / 4e8, WithinRel(kf, 1e-14));    // one stiffness factor for both
    REQUIRE_THAT(x.coeffs.tau_max / 1e5, WithinRel(sf, 1e-14));
    kmin = std::min(kmin, kf), kmax = std::max(kmax, kf), smin = std::min(smin, sf), smax = std::max(smax, sf);
    ksum += kf;
  }
  INFO("stiffness factors in [" << kmin << ", " << kmax << "], strength factors in [" << smin << ", " << smax << "]");
  REQUIRE(differ > b1.formed() / 2);
  REQUIRE(kmin >= 0.8);
  REQUIRE(kmax <= 1.2);
  REQUIRE(kmin < 0.82);
  REQUIRE(kmax > 1.18);
  REQUIRE(smin >= 0.6);
  REQUIRE(smax <= 1.4);
  REQUIRE(smin < 0.63);
  REQUIRE(smax > 1.37);
  REQUIRE_THAT(ksum / b1.formed(), WithinAbs(1.0, 0.02));
}
