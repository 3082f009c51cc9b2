#include "diagnosis/diagnose_context.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "diagnosis/format.hpp"

namespace diagnosis::detail {

FitSummary summarize(const Recording& rec, const SimResult& r, const Context& ctx, const Samples& s) {
  const AlignedForce a = align_force(rec, r.force);
  const FitStatistics f = fit_statistics(a, align_profiles(rec, r.profiles));
  FitSummary out;
  out.rms_fx = f.rms_fx;
  out.rms_fz = f.rms_fz;
  out.rms_profile = f.rms_profile;
  out.n_force = f.n_force;
  out.n_profile = f.n_profile;
  out.chi2 = ctx.chi2(s, -1, ctx.mask_of({&s}));
  const std::vector<char> mask = ctx.mask_of({&s});
  const auto all = ctx.blocks(ctx.select(-1, mask), s);
  out.sys_fx = systematic_residual(all.force);
  out.sys_profile = systematic_residual(all.profile);
  const auto held = ctx.blocks(ctx.select(0, mask), s);
  out.sys_fx_held = systematic_residual(held.force);
  out.sys_profile_held = systematic_residual(held.profile);
  out.sys_held = pooled_systematic({&held.force, &held.profile});
  return out;
}

// sd of one profile point's residual from the scatter between stations: at each y of a grid the
// stations share, the deviations of the station residuals from their mean; a robust pooled sd
// (1.4826 MAD) times sqrt(S/(S-1)). A systematic effect that is the same at every station
// cancels; the recording's measurement noise and the bin-to-bin scatter of the profiles (what a
// systematic difference must stand out against) remain. NaN when fewer than two stations share
// a grid.
double station_scatter_sd(const std::vector<AlignedProfile>& ps) {
  if (ps.size() < 2) return kNaN;
  const std::size_t n = ps[0].y.size();
  for (const AlignedProfile& p : ps)
    if (p.y.size() != n) return kNaN;
  std::vector<double> dev;
  const double S = static_cast<double>(ps.size());
  for (std::size_t k = 0; k < n; ++k) {
    double sum = 0;
    int cnt = 0;
    for (const AlignedProfile& p : ps) {
      if (std::abs(p.y[k] - ps[0].y[k]) > 1e-9) return kNaN;
      const double r = p.z_rec[k] - p.z_sim[k];
      if (std::isfinite(r)) { sum += r; ++cnt; }
    }
    if (cnt != static_cast<int>(ps.size())) continue;
    for (const AlignedProfile& p : ps) dev.push_back(p.z_rec[k] - p.z_sim[k] - sum / cnt);
  }
  if (dev.size() < 8) return kNaN;
  auto med = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double m0 = med(dev);
  for (double& d : dev) d = std::abs(d - m0);
  return 1.4826 * med(dev) * std::sqrt(S / (S - 1));
}

// The profile noise's correlation along y from the scatter between stations: each station's
// residual less the stations' mean residual at each y (a systematic difference that is the same at
// every station cancels), estimate_noise of each such series, rho and rho_se averaged over the
// stations (rho_se / sqrt(stations)). rho < 0 when fewer than two stations share a grid of at
// least 8 points.
NoiseEstimate station_scatter_correlation(const std::vector<AlignedProfile>& ps) {
  NoiseEstimate out;
  out.rho = -1;
  if (ps.size() < 2) return out;
  const std::size_t n = ps[0].y.size();
  for (const AlignedProfile& p : ps)
    if (p.y.size() != n) return out;
  std::vector<std::vector<double>> dev(ps.size());
  for (std::size_t k = 0; k < n; ++k) {
    double sum = 0;
    bool all = true;
    for (const AlignedProfile& p : ps) {
      if (std::abs(p.y[k] - ps[0].y[k]) > 1e-9) return out;
      const double r = p.z_rec[k] - p.z_sim[k];
      all = all && std::isfinite(r);
      sum += r;
    }
    if (!all) continue;
    for (std::size_t s = 0; s < ps.size(); ++s) dev[s].push_back(ps[s].z_rec[k] - ps[s].z_sim[k] - sum / static_cast<double>(ps.size()));
  }
  if (dev[0].size() < 8) return out;
  double rho = 0, se = 0;
  for (const auto& d : dev) {
    const NoiseEstimate e = estimate_noise(d);
    rho += e.rho;
    se += e.rho_se;
  }
  const double S = static_cast<double>(dev.size());
  out.rho = rho / S;
  out.rho_se = se / S / std::sqrt(S);
  return out;
}

// force_noise: the draft residual's noise when it is known (from a replicate), else null and
// estimated from the residual.
Located locate(const Recording& rec, const SimResult& r, double sigma_point, const NoiseEstimate* force_noise,
               const LocateOptions& o) {
  Located L;
  const AlignedForce a = align_force(rec, r.force);
  L.force = locate_force_regions(rec, a, ForceComponent::fx, o, force_noise);
  const std::vector<AlignedProfile> ps = align_profiles(rec, r.profiles);
  const MeanProfileResidual m = mean_profile_residual(ps);
  if (m.y.size() >= 8) {
    // the mean over stations of one point's noise: sigma_point / sqrt(stations); its correlation
    // along y from the residual itself
    NoiseEstimate pn = estimate_noise(m.residual);
    double mean_st = 0;
    for (int c : m.stations) mean_st += c;
    mean_st /= static_cast<double>(m.stations.size());
    pn.sigma = sigma_point / std::sqrt(std::max(1.0, mean_st));
    pn.n = 0;
    L.profile = locate_regions(m.y, m.residual, m.z_sim, m.z_rec, pn, o);
  }
  L.layer_draft_sim = r.layer_draft;
  return L;
}

bool anything(const Located& L) { return !L.force.regions.empty() || !L.profile.regions.empty(); }


namespace {
// Parabola through three points: returns (vertex x, second derivative), or NaN when flat/concave.
std::pair<double, double> parabola(double x0, double y0, double x1, double y1, double x2, double y2) {
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double A = (d12 - d01) / (x2 - x0);   // half the second derivative
  if (!(A > 0)) return {kNaN, kNaN};
  const double B = d01 - A * (x0 + x1);
  return {-B / (2 * A), 2 * A};
}
}  // namespace

// Fits one magnitude p of effect `c` (its other parameters `fixed`) with the effects `others` on,
// by successive parabolic interpolation of the fit-half chi-square against `ref` (the model the
// mask is taken with), starting from the evaluations in `seed` and the first trial p_next.
Fit1D fit_magnitude(Context& ctx, const std::vector<EffectSetting>& others, const CandidateSpec& c,
                    const std::map<std::string, double>& fixed, std::vector<Eval> seed, double p_next,
                    const Samples& ref, int max_evals) {
  Fit1D F;
  F.ev = std::move(seed);
  auto setting_at = [&](double p) {
    EffectSetting e{c.effect, fixed};
    e.params[c.magnitude] = p;
    return e;
  };
  auto chi = [&](const Eval& e) { return ctx.chi2(e.m, 1, ctx.mask_of({&ref, &e.m})); };
  for (int it = 0; it < max_evals; ++it) {
    bool seen = false;
    for (const Eval& e : F.ev)
      if (std::abs(e.p - p_next) <= 1e-6 * std::max(1.0, std::abs(e.p))) seen = true;
    if (seen) break;
    std::vector<EffectSetting> with = others;
    with.push_back(setting_at(p_next));
    Eval e{p_next, {}, {}};
    e.m = ctx.run(with, &e.r);
    ++F.sims;
    F.ev.push_back(std::move(e));
    if (F.ev.size() < 3) {
      p_next = std::clamp(F.ev[0].p + 0.5 * (F.ev[1].p - F.ev[0].p), c.lower, c.upper);
      continue;
    }
    std::vector<std::size_t> idx(F.ev.size());
    for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
    std::sort(idx.begin(), idx.end(), [&](std::size_t u, std::size_t v) { return chi(F.ev[u]) < chi(F.ev[v]); });
    std::array<std::size_t, 3> b3{idx[0], idx[1], idx[2]};
    std::sort(b3.begin(), b3.end(), [&](std::size_t u, std::size_t v) { return F.ev[u].p < F.ev[v].p; });
    const auto [vx, curv] = parabola(F.ev[b3[0]].p, chi(F.ev[b3[0]]), F.ev[b3[1]].p, chi(F.ev[b3[1]]), F.ev[b3[2]].p,
                                     chi(F.ev[b3[2]]));
    (void)curv;
    if (!std::isfinite(vx)) {   // not convex yet: step past the best point, away from the worst
      const Eval& best = F.ev[idx[0]];
      const Eval& worst = F.ev[idx.back()];
      p_next = std::clamp(best.p + (best.p - worst.p), c.lower, c.upper);
    } else {
      p_next = std::clamp(vx, c.lower, c.upper);
    }
  }
  for (std::size_t k = 1; k < F.ev.size(); ++k)
    if (chi(F.ev[k]) < chi(F.ev[F.best])) F.best = k;
  // uncertainty from the curvature through the best point and its two nearest neighbours,
  // inflated for the autocorrelation (n / n_eff)
  if (F.ev.size() >= 3) {
    const double pb = F.ev[F.best].p;
    std::vector<std::size_t> near(F.ev.size());
    for (std::size_t k = 0; k < near.size(); ++k) near[k] = k;
    std::sort(near.begin(), near.end(),
              [&](std::size_t u, std::size_t v) { return std::abs(F.ev[u].p - pb) < std::abs(F.ev[v].p - pb); });
    std::array<std::size_t, 3> n3{near[0], near[1], near[2]};
    std::sort(n3.begin(), n3.end(), [&](std::size_t u, std::size_t v) { return F.ev[u].p < F.ev[v].p; });
    const auto [vx, curv] = parabola(F.ev[n3[0]].p, chi(F.ev[n3[0]]), F.ev[n3[1]].p, chi(F.ev[n3[1]]), F.ev[n3[2]].p,
                                     chi(F.ev[n3[2]]));
    (void)vx;
    const std::vector<char> m = ctx.mask_of({&ref, &F.ev[F.best].m});
    if (std::isfinite(curv)) F.sd = std::sqrt(2.0 / curv) * std::sqrt(ctx.n_raw(1, m) / std::max(1.0, ctx.n_eff(1, m)));
  }
  return F;
}
EnsembleNoise ensemble_noise(const Recording& rec, const std::vector<SimResult>& members, const SimResult& mean) {
  const double K = static_cast<double>(members.size());
  const AlignedForce M = align_force(rec, mean.force);
  std::vector<AlignedForce> A;
  for (const SimResult& m : members) A.push_back(align_force(rec, m.force));
  double ss = 0;
  for (const AlignedForce& a : A)
    for (std::size_t i = 0; i < a.size(); ++i) ss += (a.fx_sim[i] - M.fx_sim[i]) * (a.fx_sim[i] - M.fx_sim[i]);
  const double s2 = ss / ((K - 1) * static_cast<double>(M.size()));   // one realization's variance
  std::vector<double> diff(M.size()), res(M.size());
  for (std::size_t i = 0; i < M.size(); ++i) {
    diff[i] = A[1].fx_sim[i] - A[0].fx_sim[i];
    res[i] = M.fx_rec[i] - M.fx_sim[i];
  }
  EnsembleNoise out;
  out.force = estimate_noise_null(diff);   // its rho: the correlation of one realization's noise
  double meas2 = 0;
  if (rec.conditions.noise_force) {
    meas2 = *rec.conditions.noise_force * *rec.conditions.noise_force;
  } else {   // the white excess of the residual over what the model's own scatter carries there
    const double wd = white_noise_sd(diff), wr = white_noise_sd(res);
    meas2 = std::max(0.0, wr * wr - (1 + 1 / K) * wd * wd / 2);
  }
  out.force.sigma = std::sqrt(s2 * (1 + 1 / K) + meas2);
  // profiles: the members' spread at every station point where all have a value
  std::vector<std::vector<AlignedProfile>> P;
  for (const SimResult& m : members) P.push_back(align_profiles(rec, m.profiles));
  double ps = 0;
  std::size_t cnt = 0;
  for (std::size_t st = 0; st < P[0].size(); ++st)
    for (std::size_t k = 0; k < P[0][st].z_sim.size(); ++k) {
      double sum = 0;
      bool all = true;
      for (const auto& p : P) {
        const double z = p[st].z_sim[k];
        all = all && std::isfinite(z);
        sum += z;
      }
      if (!all) continue;
      const double mz = sum / K;
      for (const auto& p : P) ps += (p[st].z_sim[k] - mz) * (p[st].z_sim[k] - mz);
      ++cnt;
    }
  if (cnt >= 8) {
    const double m = rec.conditions.noise_profile.value_or(0.0);
    out.profile = std::sqrt(ps / ((K - 1) * static_cast<double>(cnt)) * (1 + 1 / K) + m * m);
  }
  return out;
}

}  // namespace diagnosis::detail

namespace diagnosis {

// The base model of an ensemble (diagnose.hpp; moved from diagnose.cpp, issue #22).
SimResult mean_result(const std::vector<SimResult>& runs) {
  if (runs.empty()) throw std::invalid_argument("mean_result: no runs");
  const SimResult& f = runs.front();
  if (f.force.x.size() < 2) throw std::invalid_argument("mean_result: the first run's trace has fewer than 2 samples");
  SimResult out;
  out.force.x = f.force.x;
  out.force.fx.assign(f.force.x.size(), 0.0);
  out.force.fz.assign(f.force.x.size(), 0.0);
  const double K = static_cast<double>(runs.size());
  for (const SimResult& r : runs) {
    const bool same = r.force.x == f.force.x;
    if (r.force.fx.size() != r.force.x.size() || r.force.fz.size() != r.force.x.size() || r.force.x.size() < 2)
      throw std::invalid_argument("mean_result: a run's trace is malformed");
    if (same) {
      for (std::size_t i = 0; i < f.force.x.size(); ++i) {
        out.force.fx[i] += r.force.fx[i] / K;
        out.force.fz[i] += r.force.fz[i] / K;
      }
      continue;
    }
    const LinearInterp ix(r.force.x, r.force.fx, LinearInterp::Ends::clamp), iz(r.force.x, r.force.fz, LinearInterp::Ends::clamp);
    for (std::size_t i = 0; i < f.force.x.size(); ++i) {
      out.force.fx[i] += ix(f.force.x[i]) / K;
      out.force.fz[i] += iz(f.force.x[i]) / K;
    }
  }
  for (std::size_t st = 0; st < f.profiles.size(); ++st) {
    StationProfile p;
    p.station_x = f.profiles[st].station_x;
    p.y = f.profiles[st].y;
    p.z.assign(p.y.size(), detail::kNaN);
    for (std::size_t k = 0; k < p.y.size(); ++k) {
      double sum = 0;
      int n = 0;
      for (const SimResult& r : runs) {
        if (r.profiles.size() != f.profiles.size() || std::abs(r.profiles[st].station_x - p.station_x) > limits::kStationTolerance ||
            r.profiles[st].y.size() != p.y.size())
          throw std::invalid_argument("mean_result: the runs' profiles differ in stations or points");
        const double z = r.profiles[st].z[k];
        if (std::isfinite(z)) { sum += z; ++n; }
      }
      if (n > 0) p.z[k] = sum / n;
    }
    out.profiles.push_back(std::move(p));
  }
  for (const SimResult& r : runs)
    for (const auto& [k, v] : r.layer_draft) out.layer_draft[k] += v / K;
  return out;
}

}  // namespace diagnosis
