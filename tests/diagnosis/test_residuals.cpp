#include "diagnosis/residuals.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>

using namespace diagnosis;
using Catch::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

// DIAG_PRINT=1 prints the measured rates (they are quoted in diagnosis/residuals.hpp).
void report(const char* what, double value) {
  if (std::getenv("DIAG_PRINT")) std::printf("  measured: %-60s %.4f\n", what, value);
}

// Stationary Gaussian AR(1): marginal sd sigma, lag-1 correlation rho.
std::vector<double> ar1(std::size_t n, double sigma, double rho, std::mt19937_64& g) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> e(n);
  e[0] = N(g);
  const double s = std::sqrt(1 - rho * rho);
  for (std::size_t i = 1; i < n; ++i) e[i] = rho * e[i - 1] + s * N(g);
  for (double& v : e) v *= sigma;
  return e;
}

// A smooth draft-like trace, N: mean about 1000, slow oscillation and drift along x (m).
double smooth_force(double x) { return 1000.0 + 150.0 * std::sin(2 * kPi * x / 0.45) + 80.0 * x; }

struct Track {
  std::vector<double> x, sim;
};
// n samples at spacing h (m) starting at x0
Track track(std::size_t n, double x0 = 0.3, double h = 1e-3) {
  Track t;
  for (std::size_t i = 0; i < n; ++i) {
    t.x.push_back(x0 + h * static_cast<double>(i));
    t.sim.push_back(smooth_force(t.x.back()));
  }
  return t;
}

// A recording of the given force samples with two stations, for the convenience functions.
Recording make_recording(const std::vector<double>& x, const std::vector<double>& fx,
                         const std::vector<double>& fz) {
  Recording r;
  r.conditions.name = "synthetic";
  r.conditions.depth = 0.18;
  r.conditions.nominal_speed = 1.4;
  r.conditions.bin_length = 1.2;
  r.conditions.zone_x0 = x.front();
  r.conditions.zone_x1 = x.back();
  r.conditions.stations = {0.4, 0.6, 0.8, 1.0};
  r.force.x = x;
  r.force.fx = fx;
  r.force.fz = fz;
  for (std::size_t i = 0; i < x.size(); ++i) r.force.t.push_back(1e-3 * static_cast<double>(i));
  for (double s : r.conditions.stations) {
    StationProfile p;
    p.station_x = s;
    for (int j = 0; j <= 100; ++j) {
      p.y.push_back(-0.25 + 0.005 * j);
      p.z.push_back(0.0);
    }
    r.profiles.push_back(p);
  }
  return r;
}

// The trench profile shape: floor at -0.18 m over |y| < 0.08, ridges of 2 cm at |y| = 0.12 m.
double trench_z(double y) {
  if (std::abs(y) < 0.08) return -0.18;
  return 0.02 * std::exp(-std::pow((std::abs(y) - 0.12) / 0.03, 2));
}

}  // namespace

// ------------------------------------------------------------------------------------ noise

TEST_CASE("interpolation: linear inside, NaN or the end value outside, non-finite points skipped",
          "[diagnosis][interp]") {
  const std::vector<double> x = {0.0, 1.0, 2.0, 3.0}, y = {0.0, 10.0, std::nan(""), 40.0};
  const LinearInterp in(x, y), cl(x, y, LinearInterp::Ends::clamp);
  CHECK(in(0.5) == Approx(5.0));
  CHECK(in(1.0) == Approx(10.0));
  CHECK(in(2.0) == Approx(25.0));   // between (1, 10) and (3, 40): the NaN point is skipped
  CHECK(std::isnan(in(-0.1)));
  CHECK(std::isnan(in(3.1)));
  CHECK(cl(-0.1) == Approx(0.0));
  CHECK(cl(3.1) == Approx(40.0));
  CHECK(std::isnan(cl(std::nan(""))));
}

TEST_CASE("noise: white noise on a smooth signal, n = 500, within 15 %", "[diagnosis][noise]") {
  const double sigma = 40.0;
  int ok_ar = 0, ok_white = 0, rho_small = 0;
  double worst = 0;
  const int seeds = 200;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 g(static_cast<std::uint64_t>(seed));
    const Track t = track(500);
    const auto e = ar1(500, sigma, 0.0, g);
    std::vector<double> r(500);
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = t.sim[i] + e[i];
    const NoiseEstimate est = estimate_noise(r);
    const double err = std::abs(est.sigma / sigma - 1);
    worst = std::max(worst, err);
    ok_ar += err <= 0.15;
    ok_white += std::abs(white_noise_sd(r) / sigma - 1) <= 0.15;
    rho_small += est.rho <= 0.15;
  }
  report("white n=500: fraction of seeds with sigma within 15 % (AR(1) fit)", ok_ar / double(seeds));
  report("white n=500: worst relative error of sigma (AR(1) fit)", worst);
  report("white n=500: fraction within 15 % (MAD of first differences)", ok_white / double(seeds));
  report("white n=500: fraction with estimated rho <= 0.15", rho_small / double(seeds));
  CHECK(ok_ar == seeds);
  CHECK(ok_white >= 0.98 * seeds);
  CHECK(rho_small >= 0.95 * seeds);
}

TEST_CASE("noise: AR(1) noise, rho = 0.7, on a smooth signal with a step", "[diagnosis][noise]") {
  const double sigma = 40.0, rho = 0.7;
  const double lr_true = sigma * std::sqrt((1 + rho) / (1 - rho));
  int ok_sigma = 0, ok_rho = 0, ok_lr = 0;
  const int seeds = 60;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937_64 g(1000u + static_cast<std::uint64_t>(seed));
    const Track t = track(2000);
    const auto e = ar1(2000, sigma, rho, g);
    std::vector<double> r(2000);
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = t.sim[i] + e[i] + (i > 700 && i < 1000 ? 150.0 : 0.0);
    const NoiseEstimate est = estimate_noise(r);
    ok_sigma += std::abs(est.sigma / sigma - 1) <= 0.15;
    ok_rho += std::abs(est.rho - rho) <= 0.1;
    ok_lr += std::abs(est.long_run_sigma() / lr_true - 1) <= 0.25;
  }
  report("AR(1) rho=0.7 n=2000: fraction sigma within 15 %", ok_sigma / double(seeds));
  report("AR(1) rho=0.7 n=2000: fraction |rho error| <= 0.1", ok_rho / double(seeds));
  report("AR(1) rho=0.7 n=2000: fraction long-run sigma within 25 %", ok_lr / double(seeds));
  CHECK(ok_sigma >= 0.95 * seeds);
  CHECK(ok_rho >= 0.95 * seeds);
  CHECK(ok_lr >= 0.95 * seeds);
}

TEST_CASE("noise: variance of a mean under AR(1) is the double sum", "[diagnosis][noise]") {
  for (double rho : {0.0, 0.3, 0.9}) {
    for (std::size_t m : {1u, 2u, 7u, 40u}) {
      double s = 0;
      for (std::size_t i = 0; i < m; ++i)
        for (std::size_t j = 0; j < m; ++j)
          s += std::pow(rho, std::abs(static_cast<double>(i) - static_cast<double>(j)));
      const NoiseEstimate n{2.0, rho, 0};
      CHECK(variance_of_mean(n, m) == Approx(4.0 * s / double(m * m)).epsilon(1e-12));
    }
  }
  // many samples: n_eff -> m (1 - rho)/(1 + rho)
  CHECK(effective_sample_size(100000, 0.6) == Approx(100000 * 0.4 / 1.6).epsilon(1e-3));
  CHECK(effective_sample_size(50, 0.0) == Approx(50));
  CHECK(NoiseEstimate{3.0, 0.6, 0}.long_run_sigma() == Approx(6.0));
  CHECK_THROWS_AS(estimate_noise(std::vector<double>{1, 2, 3}), std::invalid_argument);
  const std::vector<double> flat(50, 3.0);
  CHECK(estimate_noise(flat).sigma == 0.0);
}

// ------------------------------------------------------------------------------------ locating

namespace {

// false-region rate over seeds: pure-noise residuals, noise estimated from them
double false_rate(int seeds, std::size_t n, double rho, std::uint64_t base) {
  int hits = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 g(base + static_cast<std::uint64_t>(seed));
    const Track t = track(n);
    const auto r = ar1(n, 50.0, rho, g);
    const LocateResult res = locate_regions(t.x, r, t.sim, {}, estimate_noise(r));
    hits += !res.regions.empty();
  }
  return hits / double(seeds);
}

struct StepOutcome {
  bool found = false;        // a significant region with both ends within 2 spacings
  bool extra = false;        // any other significant region
  double mean = 0, relative = 0;
};

// recorded = sim (1 + 0.15 on samples [a, b]) + noise; the residual against sim is located.
StepOutcome hidden_step(std::uint64_t seed, std::size_t n, double rho, std::size_t a, std::size_t b) {
  std::mt19937_64 g(seed);
  const Track t = track(n);
  const auto e = ar1(n, 50.0, rho, g);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = (i >= a && i <= b ? 0.15 * t.sim[i] : 0.0) + e[i];
  const LocateResult res = locate_regions(t.x, r, t.sim, {}, estimate_noise(r));
  StepOutcome o;
  const double h = t.x[1] - t.x[0];
  for (const Region& g2 : res.regions) {
    if (std::abs(g2.from - t.x[a]) <= 2 * h + 1e-12 && std::abs(g2.to - t.x[b]) <= 2 * h + 1e-12) {
      o.found = true;
      o.mean = g2.mean_residual;
      o.relative = g2.relative;
    } else {
      o.extra = true;
    }
  }
  return o;
}

}  // namespace

TEST_CASE("locate: nothing on pure noise (false-region rate <= 5 %)", "[diagnosis][locate]") {
  const double white = false_rate(200, 600, 0.0, 1);
  const double corr = false_rate(100, 600, 0.6, 5000);
  report("pure white noise, n=600, 200 seeds: false-region rate", white);
  report("pure AR(1) rho=0.6 noise, n=600, 100 seeds: false-region rate", corr);
  CHECK(white <= 0.05);
  CHECK(corr <= 0.05);
}

TEST_CASE("locate: a hidden +15 % step is found within 2 sample spacings", "[diagnosis][locate]") {
  // noise sd 50 N = 5 % of the ~1000 N draft; the step is samples 200..349 of 600 (x 0.5..0.649 m)
  int found_w = 0, extra_w = 0, found_c = 0, extra_c = 0;
  double mean_rel = 0;
  const int seeds = 60;
  for (int seed = 0; seed < seeds; ++seed) {
    const StepOutcome w = hidden_step(100u + static_cast<std::uint64_t>(seed), 600, 0.0, 200, 349);
    found_w += w.found;
    extra_w += w.extra;
    if (w.found) mean_rel += w.relative;
    const StepOutcome c = hidden_step(900u + static_cast<std::uint64_t>(seed), 600, 0.6, 200, 349);
    found_c += c.found;
    extra_c += c.extra;
  }
  mean_rel /= std::max(found_w, 1);
  report("step +15 %, white sd 5 %: detection rate (both ends within 2 spacings)", found_w / double(seeds));
  report("step +15 %, white sd 5 %: rate of other (spurious) regions", extra_w / double(seeds));
  report("step +15 %, white sd 5 %: mean relative magnitude found", mean_rel);
  report("step +15 %, AR(1) rho=0.6 sd 5 %: detection rate (within 2 spacings)", found_c / double(seeds));
  report("step +15 %, AR(1) rho=0.6 sd 5 %: rate of other regions", extra_c / double(seeds));
  CHECK(found_w >= 0.90 * seeds);
  CHECK(extra_w <= 0.10 * seeds);
  CHECK(mean_rel == Approx(0.15).margin(0.01));
  CHECK(found_c >= 0.85 * seeds);
  CHECK(extra_c <= 0.15 * seeds);
}

TEST_CASE("locate: a whole-zone offset is one region; input errors", "[diagnosis][locate]") {
  std::mt19937_64 g(7);
  const Track t = track(400);
  auto r = ar1(400, 50.0, 0.0, g);
  for (double& v : r) v -= 30.0;   // -3 % everywhere: 30 / (50 / sqrt 400) = 12 sd
  const LocateResult res = locate_regions(t.x, r, t.sim, {}, estimate_noise(r));
  REQUIRE(res.regions.size() == 1);
  CHECK(res.regions[0].first == 0);
  CHECK(res.regions[0].last == 399);
  CHECK(res.regions[0].mean_residual == Approx(-30).margin(10));
  CHECK(res.regions[0].z < -5);
  CHECK(res.regions[0].p_adjusted < 1e-6);
  CHECK(res.segments.size() == 1);
  // deterministic
  const LocateResult again = locate_regions(t.x, r, t.sim, {}, estimate_noise(r));
  CHECK(again.cusum_threshold == res.cusum_threshold);
  CHECK_THROWS_AS(locate_regions(t.x, r, t.sim, {}, NoiseEstimate{0.0, 0.0, 0}), std::invalid_argument);
  CHECK_THROWS_AS(locate_regions(std::vector<double>(3, 0.0), r, {}, {}, NoiseEstimate{1, 0, 0}),
                  std::invalid_argument);
}

// ------------------------------------------------------------------------------------ alignment

TEST_CASE("align: force interpolation, duplicates averaged, coverage required", "[diagnosis][align]") {
  std::vector<double> x, fx, fz;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(0.01 * i);
    fx.push_back(100.0 + i);
    fz.push_back(-5.0);
  }
  Recording rec = make_recording(x, fx, fz);
  rec.conditions.zone_x0 = 0.195;
  rec.conditions.zone_x1 = 0.505;
  ForceTrace sim;
  for (int i = 0; i <= 70; ++i) {   // linear in x on a different grid, two samples at x = 0.3
    const double xs = 0.0075 * i;
    sim.x.push_back(xs);
    sim.fx.push_back(2.0 + 300.0 * xs);
    sim.fz.push_back(1.0 - xs);
    if (i == 40) {
      sim.x.push_back(xs);
      sim.fx.push_back(2.0 + 300.0 * xs + 10.0);
      sim.fz.push_back(1.0 - xs - 10.0);
    }
  }
  const AlignedForce a = align_force(rec, sim);
  REQUIRE(a.size() == 31);
  CHECK(a.first_index == 20);
  CHECK(a.x.front() == Approx(0.2));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double shift = std::abs(a.x[i] - 0.3) < 1e-12 ? 5.0 : 0.0;   // the averaged pair
    CHECK(a.fx_sim[i] == Approx(2.0 + 300.0 * a.x[i] + shift));
    CHECK(a.fz_sim[i] == Approx(1.0 - a.x[i] - shift));
    CHECK(a.fx_rec[i] == rec.force.fx[a.first_index + i]);
  }
  rec.conditions.zone_x1 = 0.6;   // beyond the simulated 0.525 m
  CHECK_THROWS_WITH(align_force(rec, sim), Contains("the simulated trace covers x in"));
  sim.x[5] = 0.0;
  CHECK_THROWS_WITH(align_force(rec, sim), Contains("simulated x decreases at sample 5"));
}

TEST_CASE("align: profiles onto the recorded y, empty simulated bins bridged", "[diagnosis][align]") {
  std::vector<double> x{0.3, 0.5, 0.7, 0.9}, f(4, 1.0);
  Recording rec = make_recording(x, f, f);
  std::vector<StationProfile> sim;
  for (double s : rec.conditions.stations) {
    StationProfile p;
    p.station_x = s + 1e-9;
    for (int j = 0; j <= 40; ++j) {   // 1 cm bins over [-0.2, 0.2]: narrower than the recording
      p.y.push_back(-0.2 + 0.01 * j);
      p.z.push_back(j == 20 ? NAN : 0.5 * p.y.back());
    }
    sim.push_back(p);
  }
  const auto al = align_profiles(rec, sim);
  REQUIRE(al.size() == 4);
  const AlignedProfile& p = al[2];
  CHECK(p.station_x == 0.8);
  for (std::size_t j = 0; j < p.y.size(); ++j) {
    if (std::abs(p.y[j]) > 0.2 + 1e-12)
      CHECK(std::isnan(p.z_sim[j]));
    else
      CHECK(p.z_sim[j] == Approx(0.5 * p.y[j]).margin(1e-12));   // linear, also across the empty bin
  }
  const MeanProfileResidual m = mean_profile_residual(al);
  CHECK(m.y.size() == 81);   // |y| <= 0.2 at 5 mm
  CHECK(m.stations.front() == 4);
  CHECK(m.residual[40] == Approx(0.0).margin(1e-12));
  sim.pop_back();
  CHECK_THROWS_WITH(align_profiles(rec, sim), Contains("no simulated profile at station x = 1.0"));
}

TEST_CASE("locate: end to end on a recording, force regions and profile bands", "[diagnosis][locate]") {
  std::mt19937_64 g(42);
  const std::size_t n = 800;
  std::vector<double> x(n), fx(n), fz(n);
  const auto ex = ar1(n, 40.0, 0.5, g), ez = ar1(n, 20.0, 0.0, g);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 0.2 + 1e-3 * static_cast<double>(i);
    const double step = (x[i] >= 0.6 - 1e-12 && x[i] <= 0.75 + 1e-12) ? 1.15 : 1.0;
    fx[i] = smooth_force(x[i]) * step + ex[i];
    fz[i] = -300.0 + ez[i];
  }
  Recording rec = make_recording(x, fx, fz);
  ForceTrace sim;
  for (double xs = 0.15; xs < 1.05; xs += 0.0007) {
    sim.x.push_back(xs);
    sim.fx.push_back(smooth_force(xs));
    sim.fz.push_back(-300.0);
  }
  // profiles: recorded = trench + 1 mm noise + 6 mm on the right ridge band y in [0.10, 0.15]
  std::normal_distribution<double> N(0.0, 1e-3);
  std::vector<StationProfile> sim_p;
  for (StationProfile& p : rec.profiles) {
    StationProfile s = p;
    for (std::size_t j = 0; j < p.y.size(); ++j) {
      s.z[j] = trench_z(p.y[j]);
      const bool band = p.y[j] >= 0.10 - 1e-12 && p.y[j] <= 0.15 + 1e-12;
      p.z[j] = s.z[j] + N(g) + (band ? 6e-3 : 0.0);
    }
    sim_p.push_back(s);
  }
  validate_recording(rec);
  const AlignedForce a = align_force(rec, sim);
  const LocateResult fxr = locate_force_regions(rec, a, ForceComponent::fx);
  REQUIRE(fxr.regions.size() == 1);
  CHECK(fxr.regions[0].from == Approx(0.6).margin(2.5e-3));
  CHECK(fxr.regions[0].to == Approx(0.75).margin(2.5e-3));
  CHECK(fxr.regions[0].relative_percent() == Approx(15).margin(2));
  CHECK(fxr.noise.rho == Approx(0.5).margin(0.15));
  CHECK(locate_force_regions(rec, a, ForceComponent::fz).regions.empty());

  const auto al = align_profiles(rec, sim_p);
  const MeanProfileResidual m = mean_profile_residual(al);
  const LocateResult bands = locate_profile_bands(rec, m);
  REQUIRE(bands.regions.size() == 1);
  const Region& b = bands.regions[0];
  CHECK(b.from == Approx(0.10).margin(0.0101));
  CHECK(b.to == Approx(0.15).margin(0.0101));
  CHECK(b.mean_residual_mm() == Approx(6.0).margin(1.0));
  CHECK(std::isnan(b.relative));
  CHECK(b.z_max == Approx(0.026).margin(0.005));   // the ridge top, 2 cm + 6 mm
  CHECK(b.z_min > 0.0);
  CHECK(b.z_min < b.z_max);

  // with the recording's noise levels given, the same answers
  // (a lower bound: the larger of the given level and the residual's own estimate counts)
  const double est_f = force_residual_noise(rec, a, ForceComponent::fx).sigma;
  const double est_p = profile_residual_noise(rec, m).sigma;
  rec.conditions.noise_force = 1.0;
  rec.conditions.noise_profile = 1e-4;
  CHECK(force_residual_noise(rec, a, ForceComponent::fx).sigma == est_f);
  CHECK(profile_residual_noise(rec, m).sigma == est_p);
  rec.conditions.noise_force = 45.0;
  rec.conditions.noise_profile = 1.2e-3;   // / sqrt(4 stations)
  CHECK(force_residual_noise(rec, a, ForceComponent::fx).sigma == std::max(est_f, 45.0));
  CHECK(profile_residual_noise(rec, m).sigma == Approx(std::max(est_p, 0.6e-3)));
  CHECK(locate_force_regions(rec, a, ForceComponent::fx).regions.size() == 1);
  CHECK(locate_profile_bands(rec, m).regions.size() == 1);

  // nothing where nothing is significant
  for (std::size_t i = 0; i < n; ++i) rec.force.fx[i] = smooth_force(x[i]) + ex[i];
  for (StationProfile& p : rec.profiles)
    for (std::size_t j = 0; j < p.y.size(); ++j) p.z[j] = trench_z(p.y[j]) + N(g);
  const AlignedForce a0 = align_force(rec, sim);
  CHECK(locate_force_regions(rec, a0, ForceComponent::fx).regions.empty());
  CHECK(locate_profile_bands(rec, mean_profile_residual(align_profiles(rec, sim_p))).regions.empty());

  const FitStatistics st = fit_statistics(a0, align_profiles(rec, sim_p));
  CHECK(st.n_force == n);
  CHECK(st.rms_fx == Approx(40.0).epsilon(0.15));
  CHECK(st.rms_fz == Approx(20.0).epsilon(0.15));
  CHECK(st.n_profile == 4 * 101);
  CHECK(st.rms_profile == Approx(1e-3).epsilon(0.15));
}

// ------------------------------------------------------------------------------------ fit

TEST_CASE("fit: rms and the nested-model F test against table values", "[diagnosis][fit]") {
  CHECK(rms(std::vector<double>{3.0, -4.0, NAN}) == Approx(std::sqrt(12.5)));
  CHECK(std::isnan(rms(std::vector<double>{})));
  // F(0.95; 2, 10) = 4.10 (e.g. Montgomery, Design and Analysis of Experiments, Table IV):
  // base 1 parameter, extended 3, n_eff 13 -> df (2, 10); RSS_ext = 10 so F = (RSS_base - 10)/2.
  const NestedFTest t = nested_f_test(10.0 + 2 * 4.102821, 10.0, 1, 3, 13.0);
  CHECK(t.df1 == 2);
  CHECK(t.df2 == 10);
  CHECK(t.f == Approx(4.102821).epsilon(1e-9));
  CHECK(t.p_value == Approx(0.05).margin(2e-6));
  // F(0.99; 3, 20) = 4.94
  const NestedFTest u = nested_f_test(20.0 + 3 * 4.938193, 20.0, 2, 5, 25.0);
  CHECK(u.p_value == Approx(0.01).margin(2e-6));
  // a non-integer n_eff (autocorrelated residuals) is allowed; no improvement -> F = 0, p = 1
  CHECK(nested_f_test(50.0, 40.0, 1, 2, 37.5).df2 == 35.5);
  const NestedFTest z = nested_f_test(9.0, 10.0, 1, 2, 30.0);
  CHECK(z.f == 0.0);
  CHECK(z.p_value == 1.0);
  CHECK_THROWS_AS(nested_f_test(10, 5, 3, 3, 20), std::invalid_argument);
  CHECK_THROWS_AS(nested_f_test(10, 5, 1, 3, 3), std::invalid_argument);
  CHECK_THROWS_AS(nested_f_test(10, 0, 1, 3, 30), std::invalid_argument);
}

TEST_CASE("fit: deterministic fit / held-out split of stations and travel", "[diagnosis][fit]") {
  std::vector<double> x, f;
  for (int i = 0; i <= 64; ++i) {   // x = i/64 m: block boundaries fall exactly on samples
    x.push_back(i / 64.0);
    f.push_back(1.0);
  }
  Recording rec = make_recording(x, f, f);   // stations 0.4, 0.6, 0.8, 1.0
  rec.conditions.zone_x0 = 0.25;
  rec.conditions.zone_x1 = 0.75;
  const FitHeldOutSplit s = split_fit_heldout(rec, 4);
  CHECK(s.fit_stations == std::vector<double>{0.4, 0.8});
  CHECK(s.held_stations == std::vector<double>{0.6, 1.0});
  REQUIRE(s.fit_travel.size() == 2);
  REQUIRE(s.held_travel.size() == 2);
  CHECK(s.fit_travel[0] == std::pair<double, double>{0.25, 0.375});
  CHECK(s.held_travel[0] == std::pair<double, double>{0.375, 0.5});
  CHECK(s.fit_travel[1] == std::pair<double, double>{0.5, 0.625});
  CHECK(s.held_travel[1] == std::pair<double, double>{0.625, 0.75});
  // every zone sample (i = 16..48) exactly once; a boundary sample goes to the block after it
  CHECK(s.fit_samples.size() + s.held_samples.size() == 33);
  std::vector<int> seen(65, 0);
  for (auto i : s.fit_samples) seen[i] += 1;
  for (auto i : s.held_samples) seen[i] += 10;
  for (int i = 0; i <= 64; ++i) {
    if (i < 16 || i > 48) {
      CHECK(seen[i] == 0);
      continue;
    }
    const bool held = (i >= 24 && i < 32) || i >= 40;
    CHECK(seen[i] == (held ? 10 : 1));
  }
  const FitHeldOutSplit again = split_fit_heldout(rec, 4);
  CHECK(again.fit_samples == s.fit_samples);
  rec.conditions.stations = {0.5};
  CHECK(split_fit_heldout(rec, 2).held_stations.empty());
  CHECK_THROWS_AS(split_fit_heldout(rec, 1), std::invalid_argument);
}

// ------------------------------------------------------------------ null-series noise (replicate)

namespace {
// Stationary AR(2) x_t = p1 x_{t-1} + p2 x_{t-2} + e_t, e ~ N(0, 1): with complex roots its
// autocorrelation oscillates with negative lobes, like a DEM draft's soil-failure cycle.
std::vector<double> ar2(std::size_t n, double p1, double p2, std::mt19937_64& g) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> x(n + 500, 0.0);
  for (std::size_t i = 2; i < x.size(); ++i) x[i] = p1 * x[i - 1] + p2 * x[i - 2] + N(g);
  return {x.end() - static_cast<std::ptrdiff_t>(n), x.end()};
}
// integrated autocorrelation time of that AR(2): S(0) / gamma_0 = 1 / ((1 - p1 - p2)^2 gamma_0),
// gamma_0 = (1 - p2) / ((1 + p2)((1 - p2)^2 - p1^2))
double ar2_tau(double p1, double p2) {
  const double g0 = (1 - p2) / ((1 + p2) * ((1 - p2) * (1 - p2) - p1 * p1));
  return 1.0 / ((1 - p1 - p2) * (1 - p1 - p2) * g0);
}
double tau_of(const NoiseEstimate& e) { return (1 + e.rho) / (1 - e.rho); }
}  // namespace

TEST_CASE("noise: a signal-free null series gives sigma and the integrated correlation time",
          "[diagnosis][noise]") {
  std::mt19937_64 g(77);
  SECTION("AR(1), rho = 0.7, n = 4000: sigma within 5 %, tau within 25 %") {
    const auto s = ar1(4000, 2.0, 0.7, g);
    const NoiseEstimate e = estimate_noise_null(s);
    report("null AR(1) 0.7: sigma / true", e.sigma / 2.0);
    report("null AR(1) 0.7: tau / true", tau_of(e) / (1.7 / 0.3));
    CHECK(e.sigma == Approx(2.0).epsilon(0.05));
    CHECK(tau_of(e) == Approx(1.7 / 0.3).epsilon(0.25));
    CHECK(e.rho_se > 0);
    CHECK(e.rho_se < 0.05);
  }
  SECTION("oscillating AR(2): tau errs long, but far less than an AR(1) with the lag-1 correlation") {
    const double p1 = 1.6, p2 = -0.8;
    const auto s = ar2(4000, p1, p2, g);
    const NoiseEstimate e = estimate_noise_null(s);
    const double tau = ar2_tau(p1, p2);              // 1.89
    const double lag1 = p1 / (1 - p2);               // 0.889
    const double tau_lag1 = (1 + lag1) / (1 - lag1); // 17
    report("null AR(2): tau / true", tau_of(e) / tau);
    CHECK(tau_of(e) >= tau);
    CHECK(tau_of(e) < 0.5 * tau_lag1);
  }
  SECTION("bad input") {
    CHECK_THROWS_WITH(estimate_noise_null(std::vector<double>(5, 1.0)), Contains("at least 8"));
    std::vector<double> v(20, 1.0);
    v[3] = std::nan("");
    CHECK_THROWS_WITH(estimate_noise_null(v), Contains("non-finite"));
  }
}

TEST_CASE("noise: from a replicate, measurement noise added in quadrature", "[diagnosis][noise]") {
  // three realizations a (base), b (replicate), c (the recording's soil), each AR(1) with sd 20 N
  // and rho 0.8, and 10 N of white measurement noise on the recording: the residual c - a + m has
  // sd sqrt(800 + 100) = 30 N, the null b - a has tau (1 + 0.8)/(1 - 0.8) = 9.
  std::mt19937_64 g(78);
  std::normal_distribution<double> N(0.0, 1.0);
  const std::size_t n = 4000;
  const auto a = ar1(n, 20.0, 0.8, g), b = ar1(n, 20.0, 0.8, g), c = ar1(n, 20.0, 0.8, g);
  AlignedForce base, rep;
  base.first_index = 4;
  for (std::size_t i = 0; i < n; ++i) {
    base.x.push_back(0.001 * static_cast<double>(i));
    base.fx_sim.push_back(500.0 + a[i]);
    base.fz_sim.push_back(0.0);
    base.fx_rec.push_back(500.0 + c[i] + 10.0 * N(g));
    base.fz_rec.push_back(0.0);
  }
  rep = base;
  for (std::size_t i = 0; i < n; ++i) rep.fx_sim[i] = 500.0 + b[i];
  Recording rec;
  SECTION("stated measurement noise") {
    rec.conditions.noise_force = 10.0;
    const NoiseEstimate e = force_noise_from_replicate(rec, base, rep, ForceComponent::fx);
    CHECK(e.sigma == Approx(30.0).epsilon(0.08));
    CHECK(tau_of(e) == Approx(9.0).epsilon(0.3));
  }
  SECTION("measurement noise from the white excess of the residual over the null") {
    const NoiseEstimate e = force_noise_from_replicate(rec, base, rep, ForceComponent::fx);
    CHECK(e.sigma == Approx(30.0).epsilon(0.08));
  }
  SECTION("alignments over different samples are refused") {
    rep.first_index = 5;
    CHECK_THROWS_WITH(force_noise_from_replicate(rec, base, rep, ForceComponent::fx), Contains("different samples"));
  }
}
