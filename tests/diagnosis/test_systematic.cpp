// The systematic residual and its fall test (diagnosis/systematic.hpp): blocks, their exact AR(1)
// covariance, the residual net of noise, and the calibration of the fall test under the null
// (its p-value uniform: the rate of p < alpha is alpha) and its power on a real change.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "diagnosis/residuals.hpp"
#include "diagnosis/systematic.hpp"

using namespace diagnosis;

namespace {
std::vector<double> ar1(std::size_t n, double sd, double rho, std::mt19937_64& g) {
  std::normal_distribution<double> N(0, 1);
  std::vector<double> v(n);
  double e = N(g);
  for (std::size_t k = 0; k < n; ++k) {
    e = rho * e + std::sqrt(1 - rho * rho) * N(g);
    v[k] = sd * e;
  }
  return v;
}
BlockSeries series(const std::vector<double>& r, double sd, double rho, int groups = 1) {
  BlockSeries s;
  s.residual = r;
  s.sd.assign(r.size(), sd);
  s.rho = rho;
  for (std::size_t k = 0; k < r.size(); ++k) s.group.push_back(static_cast<int>(k * groups / r.size()));
  return s;
}
}  // namespace

TEST_CASE("systematic: block length and blocks", "[diagnosis][systematic]") {
  CHECK(block_length(0.0) == 4);
  CHECK(block_length(0.5) == 12);        // tau = 3
  CHECK(block_length(0.8, 2) == 18);     // tau = 9
  const BlockSeries s = series(std::vector<double>(50, 1.0), 2.0, 0.0, 2);   // two groups of 25
  const Blocks b = make_blocks(s, 10);
  REQUIRE(b.size() == 4);                // 25 points: 2 blocks each, never across the groups
  CHECK(b.first[0] == 0);
  CHECK(b.last[1] == 24);
  CHECK(b.first[2] == 25);
  CHECK(b.last[3] == 49);
  CHECK(b.var(0) == Approx(4.0 / 12));   // white: sd^2 / m
  CHECK(b.cov[1] == 0);
  // AR(1): the block mean's variance is variance_of_mean, the neighbours' covariance positive
  BlockSeries a = series(std::vector<double>(40, 0.0), 3.0, 0.6);
  const Blocks c = make_blocks(a, 10);
  NoiseEstimate ne;
  ne.sigma = 3;
  ne.rho = 0.6;
  CHECK(c.var(1) == Approx(variance_of_mean(ne, 10)));
  CHECK(c.cov[1] > 0);
  CHECK(c.cov[2] < c.cov[1]);
  CHECK_THROWS_AS(make_blocks(series({1.0, NAN}, 1, 0), 1), std::invalid_argument);
  BlockSeries bad = series({1.0, 2.0}, 1, 0);
  bad.sd[1] = 0;
  CHECK_THROWS_AS(make_blocks(bad, 1), std::invalid_argument);
}

TEST_CASE("systematic: the residual net of noise, and its chi-square under noise alone", "[diagnosis][systematic]") {
  std::mt19937_64 g(7);
  const double sd = 30, rho = 0.6;
  double s2 = 0, off = 0;
  int reject = 0;
  const int draws = 300;
  for (int i = 0; i < draws; ++i) {
    std::vector<double> r = ar1(600, sd, rho, g);
    const Blocks b = make_blocks(series(r, sd, rho, 4), block_length(rho));
    const SystematicResidual z = systematic_residual(b);
    s2 += z.rms * z.rms;
    if (z.p_noise < 0.05) ++reject;
    for (double& v : r) v += 20.0;   // a systematic offset of 20 N
    off += systematic_residual(same_blocks(b, r)).rms;
  }
  // noise alone: the systematic residual is small against the noise of a block mean (~ 17 N
  // here) and its chi-square is calibrated; with a 20 N offset it is about 20 N
  CHECK(std::sqrt(s2 / draws) < 6.0);
  CHECK(reject <= draws * 0.05 + 3 * std::sqrt(draws * 0.05 * 0.95));
  CHECK(reject >= draws * 0.05 - 3 * std::sqrt(draws * 0.05 * 0.95));
  CHECK(off / draws == Approx(20.0).epsilon(0.1));
}

TEST_CASE("systematic: the fall test is calibrated under the null and finds a real change", "[diagnosis][systematic]") {
  std::mt19937_64 g(11);
  const double sd = 30, rho = 0.5;
  const std::size_t n = 300;
  // a fitted change of a fixed shape (a ramp of +-25 N), the held-out residual pure noise (null)
  // or that change itself plus noise
  std::vector<double> change(n);
  for (std::size_t k = 0; k < n; ++k) change[k] = 50.0 * (static_cast<double>(k) / n - 0.5);
  int null_reject = 0, found = 0;
  const int draws = 400;
  for (int i = 0; i < draws; ++i) {
    const std::vector<double> e = ar1(n, sd, rho, g);
    // null: base residual = noise; the model with the change: residual = noise - change
    std::vector<double> m(n);
    for (std::size_t k = 0; k < n; ++k) m[k] = e[k] - change[k];
    const Blocks bb = make_blocks(series(e, sd, rho, 2), block_length(rho));
    const Blocks bm = same_blocks(bb, m);
    const SystematicFallTest t = systematic_fall_test({&bb}, {&bm});
    if (t.fall > 0 && t.p_value < 0.05) ++null_reject;
    // the recording holds the change: base residual = change + noise; fitted: noise
    std::vector<double> r(n);
    for (std::size_t k = 0; k < n; ++k) r[k] = change[k] + e[k];
    const Blocks rb = same_blocks(bb, r), rm = same_blocks(bb, e);
    const SystematicFallTest u = systematic_fall_test({&rb}, {&rm});
    CHECK(u.fall == Approx(u.chi2_base - u.chi2_model));
    if (u.fall > 0 && u.p_value < 0.01) ++found;
  }
  const double mean = draws * 0.05, sdn = std::sqrt(draws * 0.05 * 0.95);
  // P(fall > 0 and p < 0.05) under the null: p < 0.05 alone has rate 0.05, and fall > 0 with it
  // needs z > |d|/2 as well (|d| ~ 5 here: nearly never), so the rate is at most 5 %
  CHECK(null_reject <= mean + 3 * sdn);
  CHECK(found >= draws * 0.95);
  // pooled with a second, independent series: the z of two identical halves adds up
  const std::vector<double> e = ar1(n, sd, rho, g);
  std::vector<double> r(n);
  for (std::size_t k = 0; k < n; ++k) r[k] = change[k] + e[k];
  const Blocks bb = make_blocks(series(r, sd, rho), block_length(rho)), bm = same_blocks(bb, e);
  const SystematicFallTest one = systematic_fall_test({&bb}, {&bm});
  const SystematicFallTest two = systematic_fall_test({&bb, &bb}, {&bm, &bm});
  CHECK(two.z == Approx(std::sqrt(2.0) * one.z));
  CHECK(two.blocks == 2 * one.blocks);
}
