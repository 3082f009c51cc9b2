#include "diagnosis/residuals.hpp"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

namespace diagnosis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRhoMax = 0.98;
constexpr double kRhoUpperZ = 1.6448536269514722;   // Phi^-1(0.95)
// 1 / Phi^-1(3/4): MAD -> sd for Gaussian data (Hampel 1974).
constexpr double kMadToSd = 1.482602218505602;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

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

// Sum variances under AR(1) with unit marginal variance:
// v(m) = Var(sum of m consecutive) = v(m-1) + 1 + 2 rho (1 - rho^(m-1)) / (1 - rho).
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

// Cov of the sums of two adjacent blocks of lengths a and b (unit marginal variance):
// rho (1 - rho^a)(1 - rho^b) / (1 - rho)^2.
double adjacent_cov(std::size_t a, std::size_t b, double rho) {
  if (rho <= 0) return 0.0;
  const double d = 1 - rho;
  return rho * (1 - std::pow(rho, static_cast<double>(a))) *
         (1 - std::pow(rho, static_cast<double>(b))) / (d * d);
}

// 1 / sd(S_k - (k/L) S_L) for k in [m, L - m] (0 elsewhere), unit marginal variance:
// Var = (1-w)^2 v(k) + w^2 v(L-k) - 2 w (1-w) Cov(S_k, S_L - S_k), w = k/L.
std::vector<double> cusum_scale(std::size_t L, std::size_t m, double rho, const std::vector<double>& v) {
  std::vector<double> inv(L + 1, 0.0);
  if (L < 2 * m || L < 2) return inv;
  const double Ld = static_cast<double>(L);
  for (std::size_t k = m; k <= L - m; ++k) {
    const double w = static_cast<double>(k) / Ld;
    const double var = (1 - w) * (1 - w) * v[k] + w * w * v[L - k] -
                       2 * w * (1 - w) * adjacent_cov(k, L - k, rho);
    if (var > 0) inv[k] = 1.0 / std::sqrt(var);
  }
  return inv;
}

// Largest standardised CUSUM of x[0..L) (scale from cusum_scale, sigma the marginal sd);
// returns {T, k}, k = 0 when no split point is allowed.
std::pair<double, std::size_t> cusum_max(const double* x, std::size_t L,
                                         const std::vector<double>& scale, double sigma,
                                         std::vector<double>& prefix) {
  prefix.assign(L + 1, 0.0);
  for (std::size_t i = 0; i < L; ++i) prefix[i + 1] = prefix[i] + x[i];
  const double total = prefix[L];
  const double Ld = static_cast<double>(L);
  double best = 0;
  std::size_t best_k = 0;
  for (std::size_t k = 1; k < L; ++k) {
    if (scale[k] == 0) continue;
    const double t = std::abs(prefix[k] - (static_cast<double>(k) / Ld) * total) * scale[k] / sigma;
    if (t > best || best_k == 0) {
      best = t;
      best_k = k;
    }
  }
  return {best, best_k};
}

// (1 - a) quantile of max_k T_k over n AR(1) samples (parametric bootstrap, fixed seed).
double cusum_threshold(std::size_t n, std::size_t m, double rho, double a, int draws,
                       std::uint64_t seed, const std::vector<double>& v) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double s = std::sqrt(1 - rho * rho);
  const std::vector<double> scale = cusum_scale(n, m, rho, v);
  std::vector<double> e(n), prefix, maxima;
  maxima.reserve(static_cast<std::size_t>(draws));
  for (int d = 0; d < draws; ++d) {
    e[0] = N01(gen);
    for (std::size_t i = 1; i < n; ++i) e[i] = rho * e[i - 1] + s * N01(gen);
    maxima.push_back(cusum_max(e.data(), n, scale, 1.0, prefix).first);
  }
  std::sort(maxima.begin(), maxima.end());
  // the ceil((1 - a)(draws + 1))-th smallest (1-based), the usual Monte Carlo test quantile
  std::size_t idx = static_cast<std::size_t>(std::ceil((1 - a) * (draws + 1)));
  idx = std::clamp<std::size_t>(idx, 1, maxima.size());
  return maxima[idx - 1];
}

double mean_of(std::span<const double> v, std::size_t a, std::size_t b) {
  double s = 0;
  for (std::size_t i = a; i <= b; ++i) s += v[i];
  return s / static_cast<double>(b - a + 1);
}

}  // namespace

LinearInterp::LinearInterp(std::span<const double> xs, std::span<const double> ys, Ends ends) : ends_(ends) {
  for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i)
    if (std::isfinite(ys[i])) {
      x_.push_back(xs[i]);
      y_.push_back(ys[i]);
    }
}

double LinearInterp::operator()(double q) const {
  if (x_.empty() || !std::isfinite(q)) return kNaN;
  if (q < x_.front() || q > x_.back()) {
    if (ends_ == Ends::nan) return kNaN;
    return q < x_.front() ? y_.front() : y_.back();
  }
  const auto it = std::lower_bound(x_.begin(), x_.end(), q);
  const std::size_t j = static_cast<std::size_t>(it - x_.begin());
  if (x_[j] == q) return y_[j];
  const double w = (q - x_[j - 1]) / (x_[j] - x_[j - 1]);
  return y_[j - 1] + w * (y_[j] - y_[j - 1]);
}

// ------------------------------------------------------------------------------- alignment

AlignedForce align_force(const Recording& rec, const ForceTrace& sim) {
  const std::size_t n = sim.x.size();
  if (sim.fx.size() != n || sim.fz.size() != n) bad("align_force: simulated x, fx, fz differ in length");
  if (n < 2) bad("align_force: the simulated trace needs at least 2 samples");
  // collapse runs of equal x into their mean
  std::vector<double> xs, fx, fz;
  for (std::size_t i = 0; i < n;) {
    if (!std::isfinite(sim.x[i]) || !std::isfinite(sim.fx[i]) || !std::isfinite(sim.fz[i]))
      bad("align_force: simulated sample " + std::to_string(i) + " is not finite");
    if (i > 0 && sim.x[i] < sim.x[i - 1])
      bad("align_force: simulated x decreases at sample " + std::to_string(i));
    std::size_t j = i;
    double sx = 0, sz = 0;
    while (j < n && sim.x[j] == sim.x[i]) {
      if (!std::isfinite(sim.fx[j]) || !std::isfinite(sim.fz[j]))
        bad("align_force: simulated sample " + std::to_string(j) + " is not finite");
      sx += sim.fx[j];
      sz += sim.fz[j];
      ++j;
    }
    xs.push_back(sim.x[i]);
    fx.push_back(sx / static_cast<double>(j - i));
    fz.push_back(sz / static_cast<double>(j - i));
    i = j;
  }
  const LinearInterp ix(xs, fx), iz(xs, fz);
  const Conditions& c = rec.conditions;
  const ForceSeries& f = rec.force;
  AlignedForce a;
  bool first = true;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.x[i] < c.zone_x0 || f.x[i] > c.zone_x1) continue;
    if (first) a.first_index = i;
    first = false;
    const double sfx = ix(f.x[i]), sfz = iz(f.x[i]);
    if (!std::isfinite(sfx) || !std::isfinite(sfz))
      bad("align_force: the simulated trace covers x in [" + std::to_string(xs.front()) + ", " +
          std::to_string(xs.back()) + "] m but recorded sample " + std::to_string(i) +
          " lies at x = " + std::to_string(f.x[i]) + " m in the data zone");
    a.x.push_back(f.x[i]);
    a.fx_rec.push_back(f.fx[i]);
    a.fz_rec.push_back(f.fz[i]);
    a.fx_sim.push_back(sfx);
    a.fz_sim.push_back(sfz);
  }
  return a;
}

std::vector<AlignedProfile> align_profiles(const Recording& rec,
                                           const std::vector<StationProfile>& sim,
                                           double tol) {
  std::vector<AlignedProfile> out;
  for (const StationProfile& p : rec.profiles) {
    const StationProfile* s = nullptr;
    for (const StationProfile& q : sim)
      if (std::abs(q.station_x - p.station_x) <= tol) s = &q;
    if (!s)
      bad("align_profiles: no simulated profile at station x = " + std::to_string(p.station_x) + " m");
    if (s->y.size() != s->z.size()) bad("align_profiles: simulated y and z differ in length");
    for (std::size_t j = 0; j < s->y.size(); ++j) {
      if (!std::isfinite(s->y[j])) bad("align_profiles: simulated y is not finite");
      if (j > 0 && !(s->y[j] > s->y[j - 1]))
        bad("align_profiles: simulated y must increase (station x = " + std::to_string(p.station_x) + " m)");
    }
    const LinearInterp iz(s->y, s->z);
    AlignedProfile a;
    a.station_x = p.station_x;
    a.y = p.y;
    a.z_rec = p.z;
    for (double y : p.y) a.z_sim.push_back(iz(y));
    out.push_back(std::move(a));
  }
  return out;
}

MeanProfileResidual mean_profile_residual(const std::vector<AlignedProfile>& profiles) {
  MeanProfileResidual m;
  if (profiles.empty()) return m;
  const std::vector<double>& grid = profiles.front().y;
  std::vector<LinearInterp> res, zr, zs;
  for (const AlignedProfile& p : profiles) {
    std::vector<double> r(p.y.size());
    for (std::size_t j = 0; j < p.y.size(); ++j) r[j] = p.z_rec[j] - p.z_sim[j];   // NaN stays NaN
    res.emplace_back(p.y, r);
    zr.emplace_back(p.y, p.z_rec);
    zs.emplace_back(p.y, p.z_sim);
  }
  for (double y : grid) {
    double sr = 0, szr = 0, szs = 0;
    int k = 0;
    for (std::size_t s = 0; s < profiles.size(); ++s) {
      const double r = res[s](y);
      if (!std::isfinite(r)) continue;
      sr += r;
      szr += zr[s](y);
      szs += zs[s](y);
      ++k;
    }
    if (k == 0) continue;
    m.y.push_back(y);
    m.residual.push_back(sr / k);
    m.z_rec.push_back(szr / k);
    m.z_sim.push_back(szs / k);
    m.stations.push_back(k);
  }
  return m;
}

// ------------------------------------------------------------------------------- noise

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

// ------------------------------------------------------------------------------- locating

LocateResult locate_regions(std::span<const double> pos, std::span<const double> r,
                            std::span<const double> ref, std::span<const double> band,
                            const NoiseEstimate& noise, const LocateOptions& o) {
  const std::size_t n = r.size();
  if (pos.size() != n) bad("locate_regions: positions and residuals differ in length");
  if (!ref.empty() && ref.size() != n) bad("locate_regions: reference and residuals differ in length");
  if (!band.empty() && band.size() != n) bad("locate_regions: band and residuals differ in length");
  if (n < 8) bad("locate_regions: needs at least 8 samples, got " + std::to_string(n));
  if (!(noise.sigma > 0) || !std::isfinite(noise.sigma)) bad("locate_regions: noise sigma must be > 0");
  if (!(noise.rho >= 0 && noise.rho <= kRhoMax) || !(noise.rho_se >= 0))
    bad("locate_regions: noise rho must lie in [0, 0.98] and rho_se >= 0");
  if (!(o.alpha > 0 && o.alpha < 1) || o.null_draws < 20 || o.min_segment < 1)
    bad("locate_regions: alpha in (0, 1), null_draws >= 20 and min_segment >= 1 expected");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(r[i]) || !std::isfinite(pos[i])) bad("locate_regions: non-finite sample");

  LocateResult out;
  out.noise = noise;
  // the tests use the upper 95 % bound of rho (see the header)
  NoiseEstimate used = noise;
  used.rho = noise.rho_upper();
  out.rho_used = used.rho;
  const double a_half = 0.5 * o.alpha;
  const std::vector<double> v = sum_variances(n, used.rho);
  out.cusum_threshold = cusum_threshold(n, o.min_segment, used.rho, a_half, o.null_draws, o.seed, v);

  // 1. binary segmentation
  std::vector<std::size_t> cuts{0, n};
  std::vector<std::pair<std::size_t, std::size_t>> todo{{0, n}};
  std::vector<double> prefix;
  while (!todo.empty()) {
    auto [a, b] = todo.back();
    todo.pop_back();
    const auto [t, k] = cusum_max(r.data() + a, b - a, cusum_scale(b - a, o.min_segment, used.rho, v),
                                  noise.sigma, prefix);
    if (k == 0 || !(t > out.cusum_threshold)) continue;
    cuts.push_back(a + k);
    todo.push_back({a, a + k});
    todo.push_back({a + k, b});
  }
  std::sort(cuts.begin(), cuts.end());
  // refinement: each change point re-placed at the best single split between its neighbours
  // (the first split of a segment holding two changes is pulled by both); two sweeps
  for (int sweep = 0; sweep < 2; ++sweep)
    for (std::size_t j = 1; j + 1 < cuts.size(); ++j) {
      const std::size_t a = cuts[j - 1], b = cuts[j + 1];
      const auto [t, k] = cusum_max(r.data() + a, b - a, cusum_scale(b - a, o.min_segment, used.rho, v),
                                    noise.sigma, prefix);
      if (k != 0) cuts[j] = a + k;
    }

  // 2. segment means against zero, Bonferroni over the segments
  const std::size_t K = cuts.size() - 1;
  boost::math::normal_distribution<double> N01;
  out.z_threshold = boost::math::quantile(boost::math::complement(N01, a_half / (2.0 * static_cast<double>(K))));
  auto make = [&](std::size_t first, std::size_t last) {
    Region g;
    g.first = first;
    g.last = last;
    g.from = pos[first];
    g.to = pos[last];
    const std::size_t m = last - first + 1;
    const double md = static_cast<double>(m);
    g.mean_residual = mean_of(r, first, last);
    g.z = g.mean_residual / (noise.sigma * std::sqrt(v[m]) / md);
    g.p_value = std::erfc(std::abs(g.z) / std::sqrt(2.0));
    g.p_adjusted = std::min(1.0, static_cast<double>(K) * g.p_value);
    g.n_eff = md * md / v[m];
    g.significant = g.p_adjusted < a_half;
    g.reference_mean = ref.empty() ? kNaN : mean_of(ref, first, last);
    g.relative = (ref.empty() || g.reference_mean == 0) ? kNaN : g.mean_residual / g.reference_mean;
    g.z_min = g.z_max = kNaN;
    if (!band.empty()) {
      g.z_min = *std::min_element(band.begin() + static_cast<std::ptrdiff_t>(first),
                                  band.begin() + static_cast<std::ptrdiff_t>(last + 1));
      g.z_max = *std::max_element(band.begin() + static_cast<std::ptrdiff_t>(first),
                                  band.begin() + static_cast<std::ptrdiff_t>(last + 1));
    }
    return g;
  };
  for (std::size_t s = 0; s < K; ++s) out.segments.push_back(make(cuts[s], cuts[s + 1] - 1));
  // regions: runs of adjacent significant segments of the same sign, merged (one contiguous
  // range, its pooled mean and z; p_adjusted still over the K segments)
  for (std::size_t s = 0; s < K;) {
    if (!out.segments[s].significant) {
      ++s;
      continue;
    }
    std::size_t e = s;
    while (e + 1 < K && out.segments[e + 1].significant &&
           (out.segments[e + 1].mean_residual > 0) == (out.segments[s].mean_residual > 0))
      ++e;
    Region g = e == s ? out.segments[s] : make(out.segments[s].first, out.segments[e].last);
    g.significant = true;
    out.regions.push_back(g);
    s = e + 1;
  }
  return out;
}

NoiseEstimate force_residual_noise(const Recording& rec, const AlignedForce& a, ForceComponent c) {
  const std::vector<double>& R = c == ForceComponent::fx ? a.fx_rec : a.fz_rec;
  const std::vector<double>& S = c == ForceComponent::fx ? a.fx_sim : a.fz_sim;
  std::vector<double> res(R.size());
  for (std::size_t i = 0; i < R.size(); ++i) res[i] = R[i] - S[i];
  NoiseEstimate e = estimate_noise(res);
  if (rec.conditions.noise_force) e.sigma = std::max(e.sigma, *rec.conditions.noise_force);
  return e;
}

NoiseEstimate profile_residual_noise(const Recording& rec, const MeanProfileResidual& m) {
  NoiseEstimate e = estimate_noise(m.residual);
  if (rec.conditions.noise_profile) {
    double k = 0;
    for (int s : m.stations) k += s;
    k /= static_cast<double>(m.stations.size());
    e.sigma = std::max(e.sigma, *rec.conditions.noise_profile / std::sqrt(k));
  }
  return e;
}

LocateResult locate_force_regions(const Recording& rec, const AlignedForce& a, ForceComponent c,
                                  const LocateOptions& o, const NoiseEstimate* noise) {
  const std::vector<double>& R = c == ForceComponent::fx ? a.fx_rec : a.fz_rec;
  const std::vector<double>& S = c == ForceComponent::fx ? a.fx_sim : a.fz_sim;
  std::vector<double> res(R.size());
  for (std::size_t i = 0; i < R.size(); ++i) res[i] = R[i] - S[i];
  return locate_regions(a.x, res, S, {}, noise ? *noise : force_residual_noise(rec, a, c), o);
}

LocateResult locate_profile_bands(const Recording& rec, const MeanProfileResidual& m,
                                  const LocateOptions& o) {
  return locate_regions(m.y, m.residual, {}, m.z_rec, profile_residual_noise(rec, m), o);
}

// ------------------------------------------------------------------------------- fit

double rms(std::span<const double> v) {
  double s = 0;
  std::size_t k = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x * x;
      ++k;
    }
  return k ? std::sqrt(s / static_cast<double>(k)) : kNaN;
}

FitStatistics fit_statistics(const AlignedForce& f, const std::vector<AlignedProfile>& profiles) {
  FitStatistics st;
  std::vector<double> rx(f.size()), rz(f.size()), rp;
  for (std::size_t i = 0; i < f.size(); ++i) {
    rx[i] = f.fx_rec[i] - f.fx_sim[i];
    rz[i] = f.fz_rec[i] - f.fz_sim[i];
  }
  for (const AlignedProfile& p : profiles)
    for (std::size_t j = 0; j < p.y.size(); ++j)
      if (std::isfinite(p.z_sim[j])) rp.push_back(p.z_rec[j] - p.z_sim[j]);
  st.n_force = f.size();
  st.rms_fx = rms(rx);
  st.rms_fz = rms(rz);
  st.n_profile = rp.size();
  st.rms_profile = rms(rp);
  return st;
}

NestedFTest nested_f_test(double rss_base, double rss_ext, int p_base, int p_ext, double n_eff) {
  if (!(p_base >= 0 && p_base < p_ext && static_cast<double>(p_ext) < n_eff))
    bad("nested_f_test: expected 0 <= params_base < params_extended < n_eff");
  if (!(rss_ext > 0) || !(rss_base >= 0) || !std::isfinite(rss_base) || !std::isfinite(rss_ext))
    bad("nested_f_test: expected rss_extended > 0 and rss_base >= 0, finite");
  NestedFTest t;
  t.df1 = p_ext - p_base;
  t.df2 = n_eff - p_ext;
  t.f = std::max(0.0, (rss_base - rss_ext) / t.df1) / (rss_ext / t.df2);
  boost::math::fisher_f_distribution<double> F(t.df1, t.df2);
  t.p_value = t.f > 0 ? boost::math::cdf(boost::math::complement(F, t.f)) : 1.0;
  return t;
}

FitHeldOutSplit split_fit_heldout(const Recording& rec, int blocks) {
  if (blocks < 2) bad("split_fit_heldout: travel_blocks must be >= 2");
  FitHeldOutSplit s;
  const Conditions& c = rec.conditions;
  for (std::size_t i = 0; i < c.stations.size(); ++i)
    (i % 2 == 0 ? s.fit_stations : s.held_stations).push_back(c.stations[i]);
  const double len = (c.zone_x1 - c.zone_x0) / blocks;
  for (int b = 0; b < blocks; ++b) {
    const double from = c.zone_x0 + b * len;
    const double to = b + 1 == blocks ? c.zone_x1 : c.zone_x0 + (b + 1) * len;
    (b % 2 == 0 ? s.fit_travel : s.held_travel).push_back({from, to});
  }
  for (std::size_t i = 0; i < rec.force.size(); ++i) {
    const double x = rec.force.x[i];
    if (x < c.zone_x0 || x > c.zone_x1) continue;
    int b = static_cast<int>(std::floor((x - c.zone_x0) / len));
    b = std::clamp(b, 0, blocks - 1);
    // floating-point guard: the boundary belongs to the block after it
    while (b + 1 < blocks && x >= c.zone_x0 + (b + 1) * len) ++b;
    while (b > 0 && x < c.zone_x0 + b * len) --b;
    (b % 2 == 0 ? s.fit_samples : s.held_samples).push_back(i);
  }
  return s;
}

}  // namespace diagnosis
