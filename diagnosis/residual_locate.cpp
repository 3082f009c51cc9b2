// Locating the significant regions of a residual (issue #7, diagnosis/residuals.hpp): the
// standardised CUSUM split with its AR(1) null threshold, for the draft along travel and the
// profiles across the track (split from residuals.cpp, issue #22).
#include "diagnosis/residuals.hpp"

#include <boost/math/distributions/normal.hpp>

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

}  // namespace diagnosis
