// The residual's noise (issue #7, diagnosis/residuals.hpp, "NOISE ESTIMATE"): the robust AR(1)
// fit, its bootstrap standard error, the null fit, the replicate's noise and the variance of a
// mean under AR(1) (split from residuals.cpp, issue #22).
#include "diagnosis/residuals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include "diagnosis/residuals_detail.hpp"

namespace diagnosis {

using namespace residual_detail;

namespace {

constexpr double kRhoUpperZ = 1.6448536269514722;   // Phi^-1(0.95)
// 1 / Phi^-1(3/4): MAD -> sd for Gaussian data (Hampel 1974).
constexpr double kMadToSd = 1.482602218505602;

double median(std::vector<double>& v) {
  const std::size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double hi = v[h];
  if (n % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// 1.4826 median |v - median v|
double mad_sd(std::vector<double> v) {
  const double m = median(v);
  for (double& x : v) x = std::abs(x - m);
  return kMadToSd * median(v);
}

// Scale of Gaussian data with a few gross outliers, nearly as efficient as the sd: the values
// within 3.5 MAD-sd of the median (Hampel's rejection rule, Hampel 1985) give the classical
// variance about the median, divided by the variance of N(0, 1) truncated at +-3.5,
// 1 - 2 c phi(c) / (2 Phi(c) - 1) = 0.993887 (c = 3.5). Returns the variance.
double trimmed_variance(std::vector<double>& v, std::vector<double>& work) {
  work = v;
  const double med = median(work);
  for (double& x : work) x = std::abs(x - med);
  const double s = kMadToSd * median(work);
  if (!(s > 0)) return 0.0;
  double sum = 0;
  std::size_t k = 0;
  for (double x : v)
    if (std::abs(x - med) <= 3.5 * s) {
      sum += (x - med) * (x - med);
      ++k;
    }
  return k > 1 ? sum / static_cast<double>(k - 1) / 0.993887 : 0.0;
}

}  // namespace

namespace residual_detail {

std::vector<double> sum_variances(std::size_t n, double rho) {
  std::vector<double> v(n + 1, 0.0);
  double rp = 1.0;   // rho^(m-1)
  for (std::size_t m = 1; m <= n; ++m) {
    const double cov = rho > 0 ? rho * (1 - rp) / (1 - rho) : 0.0;   // Cov(S_{m-1}, e_{m-1})
    v[m] = v[m - 1] + 1 + 2 * cov;
    rp *= rho;
  }
  return v;
}

}  // namespace residual_detail

double NoiseEstimate::long_run_sigma() const { return sigma * std::sqrt((1 + rho) / (1 - rho)); }

double white_noise_sd(std::span<const double> r) {
  if (r.size() < 3) bad("white_noise_sd: needs at least 3 values");
  std::vector<double> d(r.size() - 1);
  for (std::size_t i = 0; i + 1 < r.size(); ++i) d[i] = r[i + 1] - r[i];
  return mad_sd(std::move(d)) / std::sqrt(2.0);
}

namespace {

// The AR(1) fit of estimate_noise without the bootstrap: {sigma, rho}.
std::pair<double, double> fit_ar1(std::span<const double> r, int max_lag) {
  const std::size_t n = r.size();
  // at most n/50 lags (>= 2): a step of the signal spoils 2k of the lag-k differences, which must
  // stay a small fraction for the trimmed variance to ignore them
  const int K = std::max(1, std::min(max_lag, std::max(2, static_cast<int>(n / 50))));
  std::vector<int> lags;
  std::vector<double> logW, d, work;
  for (int k = 1; k <= K; ++k) {
    const std::size_t uk = static_cast<std::size_t>(k);
    d.clear();
    for (std::size_t i = uk; i + uk < n; ++i) d.push_back(r[i + uk] - 2 * r[i] + r[i - uk]);
    const double w = trimmed_variance(d, work);
    if (w > 0) {
      lags.push_back(k);
      logW.push_back(std::log(w));
    }
  }
  if (lags.empty()) return {0.0, 0.0};   // a constant (or linear) series: no noise seen
  // g_k(rho) = 2 (1 - rho^k)(3 - rho^k); for fixed rho, log sigma^2 = mean(log W_k - log g_k)
  auto loss = [&](double rho, double& log_s2) {
    double sum = 0;
    double lg[64];
    const std::size_t m = std::min<std::size_t>(lags.size(), 64);
    for (std::size_t j = 0; j < m; ++j) {
      const double p = std::pow(rho, lags[j]);
      lg[j] = std::log(2 * (1 - p) * (3 - p));
      sum += logW[j] - lg[j];
    }
    log_s2 = sum / static_cast<double>(m);
    double l = 0;
    for (std::size_t j = 0; j < m; ++j) l += (logW[j] - log_s2 - lg[j]) * (logW[j] - log_s2 - lg[j]);
    return l;
  };
  double ls2 = 0;
  if (lags.size() < 2) {
    loss(0.0, ls2);
    return {std::exp(0.5 * ls2), 0.0};
  }
  // coarse grid (step 0.01), then golden-section refinement around the best point
  double best_rho = 0, best = std::numeric_limits<double>::infinity();
  for (int g = 0; g <= 98; ++g) {
    const double l = loss(0.01 * g, ls2);
    if (l < best) {
      best = l;
      best_rho = 0.01 * g;
    }
  }
  double lo = std::max(0.0, best_rho - 0.01), hi = std::min(kRhoMax, best_rho + 0.01);
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 30; ++it) {
    const double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
    if (loss(a, ls2) < loss(b, ls2))
      hi = b;
    else
      lo = a;
  }
  double rho = 0.5 * (lo + hi);
  if (loss(best_rho, ls2) < loss(rho, ls2)) rho = best_rho;
  loss(rho, ls2);
  return {std::exp(0.5 * ls2), rho};
}

std::vector<double> ar1_series(std::size_t n, double sigma, double rho, std::mt19937_64& gen) {
  std::normal_distribution<double> N01(0.0, 1.0);
  const double s = std::sqrt(1 - rho * rho);
  std::vector<double> e(n);
  e[0] = N01(gen);
  for (std::size_t i = 1; i < n; ++i) e[i] = rho * e[i - 1] + s * N01(gen);
  for (double& x : e) x *= sigma;
  return e;
}

// The checks every noise estimator makes of its input (what: the function's name).
void check_series(std::span<const double> r, const char* what) {
  if (r.size() < 8) bad(std::string(what) + ": needs at least 8 values, got " + std::to_string(r.size()));
  for (double x : r)
    if (!std::isfinite(x)) bad(std::string(what) + ": the series holds a non-finite value");
}

// The sd of an estimator's rho over 40 AR(1) series of length n with the estimated sigma and
// rho: a parametric bootstrap with a fixed seed (deterministic). fit(series) returns {sigma, rho}.
template <class Fit>
double bootstrap_rho_se(std::size_t n, double sigma, double rho, std::uint64_t seed, Fit fit) {
  constexpr int kDraws = 40;
  std::mt19937_64 gen(seed);
  double s1 = 0, s2 = 0;
  for (int b = 0; b < kDraws; ++b) {
    const double rb = fit(ar1_series(n, sigma, rho, gen)).second;
    s1 += rb;
    s2 += rb * rb;
  }
  const double mean = s1 / kDraws;
  return std::sqrt(std::max(0.0, (s2 - kDraws * mean * mean) / (kDraws - 1)));
}

}  // namespace

NoiseEstimate estimate_noise(std::span<const double> r, int max_lag) {
  check_series(r, "estimate_noise");
  const std::size_t n = r.size();
  NoiseEstimate e;
  e.n = n;
  std::tie(e.sigma, e.rho) = fit_ar1(r, max_lag);
  if (!(e.sigma > 0)) return e;
  e.rho_se = bootstrap_rho_se(n, e.sigma, e.rho, 0x5eed0000u + n,
                              [max_lag](std::span<const double> x) { return fit_ar1(x, max_lag); });
  return e;
}

namespace {

// tau and sigma of a signal-free series (estimate_noise_null without the bootstrap): {sigma, rho}.
std::pair<double, double> fit_null(std::span<const double> r) {
  const std::size_t n = r.size();
  auto gamma = [&](std::size_t k) {
    double s = 0;
    for (std::size_t i = 0; i + k < n; ++i) s += r[i] * r[i + k];
    return s / static_cast<double>(n);
  };
  const double g0 = gamma(0);
  if (!(g0 > 0)) return {0.0, 0.0};
  // Geyer's initial monotone sequence: Gamma_m = gamma_2m + gamma_2m+1, summed while positive and
  // kept non-increasing; lags up to n/4 (beyond, the sample autocovariance is mostly noise)
  double sum = 0, prev = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; 2 * m + 1 < std::max<std::size_t>(2, n / 4); ++m) {
    double G = gamma(2 * m) + gamma(2 * m + 1);
    if (!(G > 0)) break;
    G = std::min(G, prev);
    prev = G;
    sum += G;
  }
  const double tau = std::max(1.0, (2 * sum - g0) / g0);
  const double rho = std::clamp((tau - 1) / (tau + 1), 0.0, kRhoMax);
  return {std::sqrt(g0), rho};
}

}  // namespace

NoiseEstimate estimate_noise_null(std::span<const double> r) {
  check_series(r, "estimate_noise_null");
  const std::size_t n = r.size();
  NoiseEstimate e;
  e.n = n;
  std::tie(e.sigma, e.rho) = fit_null(r);
  if (!(e.sigma > 0)) return e;
  e.rho_se = bootstrap_rho_se(n, e.sigma, e.rho, 0x6e756c6cu + n, [](std::span<const double> x) { return fit_null(x); });
  return e;
}

NoiseEstimate force_noise_from_replicate(const Recording& rec, const AlignedForce& base, const AlignedForce& replicate,
                                         ForceComponent c) {
  if (base.size() != replicate.size() || base.first_index != replicate.first_index)
    bad("force_noise_from_replicate: the base and replicate alignments cover different samples");
  const bool x = c == ForceComponent::fx;
  const std::vector<double>& R = x ? base.fx_rec : base.fz_rec;
  const std::vector<double>& S = x ? base.fx_sim : base.fz_sim;
  const std::vector<double>& P = x ? replicate.fx_sim : replicate.fz_sim;
  std::vector<double> null(S.size()), res(S.size());
  for (std::size_t i = 0; i < S.size(); ++i) {
    null[i] = P[i] - S[i];
    res[i] = R[i] - S[i];
  }
  NoiseEstimate e = estimate_noise_null(null);
  double meas2 = 0;
  if (rec.conditions.noise_force) {
    meas2 = *rec.conditions.noise_force * *rec.conditions.noise_force;
  } else {
    const double wr = white_noise_sd(res), wn = white_noise_sd(null);
    meas2 = std::max(0.0, wr * wr - wn * wn);
  }
  e.sigma = std::sqrt(e.sigma * e.sigma + meas2);
  return e;
}

double NoiseEstimate::rho_upper() const { return std::min(kRhoMax, rho + kRhoUpperZ * rho_se); }

double variance_of_mean(const NoiseEstimate& noise, std::size_t m) {
  if (m == 0) bad("variance_of_mean: m must be >= 1");
  const std::vector<double> v = sum_variances(m, noise.rho);
  const double md = static_cast<double>(m);
  return noise.sigma * noise.sigma * v[m] / (md * md);
}

double effective_sample_size(std::size_t m, double rho) {
  if (m == 0) return 0;
  const double md = static_cast<double>(m);
  return md * md / sum_variances(m, rho)[m];
}
}  // namespace diagnosis
