#include "diagnosis/diagnose.hpp"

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

namespace diagnosis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A model's values on the recording's samples: draft at the data-zone force samples, surface
// height at every station point (NaN where the model has none).
struct Samples {
  std::vector<double> fx, fz;
  std::vector<double> z;
};

// Which samples belong to the fit half (1) or the held-out half (0).
struct Halves {
  std::vector<char> force_fit;     // per aligned force sample
  std::vector<char> point_fit;     // per profile point (flattened station order)
  bool have_held_profile = false;
};

struct Context {
  const Recording& rec;
  const Simulator& simulate;
  AlignedForce base_force;                 // fixes the force sample set
  std::vector<double> z_rec;               // flattened station points
  std::vector<int> point_station;          // station number of each point
  std::vector<double> point_y;             // y of each point
  double sigma_f = 1, sigma_p = 1;
  double rho_f = 0, rho_p = 0;
  double rho_f_up = 0, rho_p_up = 0;       // upper 95 % bounds: the systematic residual's blocks
  std::size_t block_f = 1, block_p = 1;    // points per block
  Halves halves;
  int simulations = 0;

  // The systematic residual's blocks of recording - m over one half (fit 1, held 0, all -1):
  // the draft along travel (blocks within each travel block of the split), and the stations'
  // averaged profile across the track (stations of one y grid averaged point by point over the
  // points `mask` keeps; stations on other grids blocked one by one).
  struct SysBlocks {
    Blocks force, profile;
  };
  struct SysSelection {
    std::vector<std::size_t> force;                 // sample indices
    std::vector<int> force_group;
    std::vector<std::vector<std::size_t>> profile;  // per averaged point: the flattened points averaged
    std::vector<int> profile_group;
    std::vector<double> profile_y;
  };
  SysSelection select(int half, const std::vector<char>& mask) const {
    SysSelection S;
    int g = -1;
    for (std::size_t k = 0; k < base_force.size(); ++k) {
      if (half >= 0 && halves.force_fit[k] != half) continue;
      if (S.force.empty() || k != S.force.back() + 1 || halves.force_fit[k] != halves.force_fit[S.force.back()]) ++g;
      // all data: the travel blocks of the split are the groups too
      S.force.push_back(k);
      S.force_group.push_back(g);
    }
    // the half's stations, in order, with their points
    std::vector<std::vector<std::size_t>> st;
    for (std::size_t k = 0; k < z_rec.size(); ++k) {
      if (half >= 0 && halves.point_fit[k] != half) continue;
      const std::size_t s = static_cast<std::size_t>(point_station[k]);
      if (st.size() <= s) st.resize(s + 1);
      st[s].push_back(k);
    }
    std::vector<std::vector<std::size_t>> stations;
    for (auto& v : st)
      if (!v.empty()) stations.push_back(v);
    if (stations.empty()) return S;
    bool same = true;
    for (const auto& v : stations) {
      if (v.size() != stations[0].size()) { same = false; break; }
      for (std::size_t i = 0; i < v.size(); ++i)
        if (std::abs(point_y[v[i]] - point_y[stations[0][i]]) > 1e-9) same = false;
    }
    if (same) {
      for (std::size_t i = 0; i < stations[0].size(); ++i) {
        std::vector<std::size_t> pts;
        for (const auto& v : stations)
          if (mask[v[i]]) pts.push_back(v[i]);
        if (pts.empty()) continue;
        S.profile.push_back(pts);
        S.profile_group.push_back(0);
        S.profile_y.push_back(point_y[stations[0][i]]);
      }
    } else {
      for (std::size_t s = 0; s < stations.size(); ++s)
        for (std::size_t k : stations[s])
          if (mask[k]) {
            S.profile.push_back({k});
            S.profile_group.push_back(static_cast<int>(s));
            S.profile_y.push_back(point_y[k]);
          }
    }
    return S;
  }
  std::vector<double> force_residual(const SysSelection& S, const Samples& m) const {
    std::vector<double> r;
    for (std::size_t k : S.force) r.push_back(base_force.fx_rec[k] - m.fx[k]);
    return r;
  }
  std::vector<double> profile_residual(const SysSelection& S, const Samples& m) const {
    std::vector<double> r;
    for (const auto& pts : S.profile) {
      double sum = 0;
      for (std::size_t k : pts) sum += z_rec[k] - m.z[k];
      r.push_back(sum / static_cast<double>(pts.size()));
    }
    return r;
  }
  SysBlocks blocks(const SysSelection& S, const Samples& m) const {
    SysBlocks b;
    BlockSeries f;
    f.residual = force_residual(S, m);
    f.sd.assign(f.residual.size(), sigma_f);
    f.group = S.force_group;
    for (std::size_t k : S.force) f.pos.push_back(base_force.x[k]);
    f.rho = std::clamp(rho_f_up, 0.0, 0.98);
    b.force = make_blocks(f, block_f);
    BlockSeries p;
    p.residual = profile_residual(S, m);
    for (const auto& pts : S.profile) p.sd.push_back(sigma_p / std::sqrt(static_cast<double>(pts.size())));
    p.group = S.profile_group;
    p.pos = S.profile_y;
    p.rho = std::clamp(rho_p_up, 0.0, 0.98);
    b.profile = make_blocks(p, block_p);
    return b;
  }
  SysBlocks same(const SysBlocks& b, const SysSelection& S, const Samples& m) const {
    return {same_blocks(b.force, force_residual(S, m)), same_blocks(b.profile, profile_residual(S, m))};
  }

  Samples run(const std::vector<EffectSetting>& settings, SimResult* keep = nullptr) {
    SimResult r = simulate(settings);
    ++simulations;
    Samples s = samples_of(r);
    if (keep) *keep = std::move(r);
    return s;
  }

  Samples samples_of(const SimResult& r) const {
    const AlignedForce a = align_force(rec, r.force);
    Samples s;
    s.fx = a.fx_sim;
    s.fz = a.fz_sim;
    for (const AlignedProfile& p : align_profiles(rec, r.profiles))
      s.z.insert(s.z.end(), p.z_sim.begin(), p.z_sim.end());
    return s;
  }

  // chi-square of recording - model over one half (fit = 1, held = 0) or all (-1); profile points
  // where either model of a comparison has no value are skipped through `mask`.
  double chi2(const Samples& m, int half, const std::vector<char>& mask) const {
    double c = 0;
    for (std::size_t k = 0; k < m.fx.size(); ++k) {
      if (half >= 0 && halves.force_fit[k] != half) continue;
      const double r = (base_force.fx_rec[k] - m.fx[k]) / sigma_f;
      c += r * r;
    }
    for (std::size_t k = 0; k < m.z.size(); ++k) {
      if (!mask[k]) continue;
      if (half >= 0 && halves.point_fit[k] != half) continue;
      const double r = (z_rec[k] - m.z[k]) / sigma_p;
      c += r * r;
    }
    return c;
  }

  std::vector<char> mask_of(std::initializer_list<const Samples*> models) const {
    std::vector<char> mask(z_rec.size(), 1);
    for (const Samples* m : models)
      for (std::size_t k = 0; k < mask.size(); ++k)
        if (!std::isfinite(m->z[k]) || !std::isfinite(z_rec[k])) mask[k] = 0;
    return mask;
  }

  // effective number of independent samples in a half (-1: all)
  double n_eff(int half, const std::vector<char>& mask) const {
    double nf = 0, np = 0;
    for (std::size_t k = 0; k < halves.force_fit.size(); ++k)
      if (half < 0 || halves.force_fit[k] == half) nf += 1;
    for (std::size_t k = 0; k < mask.size(); ++k)
      if (mask[k] && (half < 0 || halves.point_fit[k] == half)) np += 1;
    return nf * (1 - rho_f) / (1 + rho_f) + np * (1 - rho_p) / (1 + rho_p);
  }
  double n_raw(int half, const std::vector<char>& mask) const {
    double n = 0;
    for (std::size_t k = 0; k < halves.force_fit.size(); ++k)
      if (half < 0 || halves.force_fit[k] == half) n += 1;
    for (std::size_t k = 0; k < mask.size(); ++k)
      if (mask[k] && (half < 0 || halves.point_fit[k] == half)) n += 1;
    return n;
  }
};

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

std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

// Parabola through three points: returns (vertex x, second derivative), or NaN when flat/concave.
std::pair<double, double> parabola(double x0, double y0, double x1, double y1, double x2, double y2) {
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double A = (d12 - d01) / (x2 - x0);   // half the second derivative
  if (!(A > 0)) return {kNaN, kNaN};
  const double B = d01 - A * (x0 + x1);
  return {-B / (2 * A), 2 * A};
}

struct Eval {
  double p;
  Samples m;
  SimResult r;
};

struct Fit1D {
  std::size_t best = 0;
  std::vector<Eval> ev;
  double sd = kNaN;
  int sims = 0;
};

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

// Ensemble mode's noise (DiagnosisOptions::ensemble): the draft's residual noise and the profile
// point noise from the K members' spread about their mean.
struct EnsembleNoise {
  NoiseEstimate force;      // of recording - mean (sigma includes (1 + 1/K) and the measurement noise)
  double profile = kNaN;    // m, one point's residual sd (NaN: fewer than 8 points)
};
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

}  // namespace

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
    p.z.assign(p.y.size(), kNaN);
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

Diagnosis diagnose(const Recording& rec, const Simulator& simulate, const std::vector<CandidateSpec>& candidates,
                   const DiagnosisOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Diagnosis D;
  Context ctx{rec, simulate, {}, {}, {}, {}, 1, 1, 0, 0, 0, 0, 1, 1, {}, 0};

  // 1. base
  std::vector<EffectSetting> current;
  const bool ens = opt.ensemble != nullptr;
  if (ens && opt.ensemble->size() < 2) throw std::invalid_argument("diagnose: an ensemble needs at least 2 realizations");
  Samples cur;
  if (ens) {
    D.base = mean_result(*opt.ensemble);
    cur = ctx.samples_of(D.base);
    D.ensemble = static_cast<int>(opt.ensemble->size());
  } else {
    cur = ctx.run(current, &D.base);
  }
  ctx.base_force = align_force(rec, D.base.force);
  const std::vector<AlignedProfile> bp = align_profiles(rec, D.base.profiles);
  for (std::size_t s = 0; s < bp.size(); ++s)
    for (std::size_t k = 0; k < bp[s].z_rec.size(); ++k) {
      ctx.z_rec.push_back(bp[s].z_rec[k]);
      ctx.point_station.push_back(static_cast<int>(s));
      ctx.point_y.push_back(bp[s].y[k]);
    }
  const EnsembleNoise en = ens ? ensemble_noise(rec, *opt.ensemble, D.base) : EnsembleNoise{};
  const bool known_noise = ens || opt.replicate;
  const NoiseEstimate nf = ens ? en.force
                         : opt.replicate ? force_noise_from_replicate(rec, ctx.base_force, align_force(rec, opt.replicate->force),
                                                                      ForceComponent::fx)
                                         : force_residual_noise(rec, ctx.base_force, ForceComponent::fx);
  D.noise_from_replicate = known_noise;
  ctx.sigma_f = nf.sigma;
  // the F tests' effective sample size uses the point estimate of the correlation (locating uses
  // its upper bound): the held-out test must pass as well, which keeps false acceptances rare
  // (measured on the no-effect recordings), while the upper bound would leave a 0.2 m data zone
  // with n_eff < 2 and no test at all
  ctx.rho_f = nf.rho;
  // one profile point's noise: the scatter between stations (station_scatter_sd); with a single
  // station, the recording's stated noise, else the difference-based estimate along y
  const MeanProfileResidual mp = mean_profile_residual(bp);
  double sp = station_scatter_sd(bp);
  if (!std::isfinite(sp) && mp.y.size() >= 8) sp = profile_residual_noise(rec, mp).sigma;
  if (!std::isfinite(sp)) sp = rec.conditions.noise_profile.value_or(0.005);
  if (rec.conditions.noise_profile) sp = std::max(sp, *rec.conditions.noise_profile);
  if (ens) {
    if (std::isfinite(en.profile)) sp = std::max(sp, en.profile);
  } else if (opt.replicate) {
    // one point's null scatter: the RMS of replicate - base over the stations' points, with the
    // recording's measurement noise in quadrature
    double s2 = 0;
    std::size_t cnt = 0;
    const std::vector<AlignedProfile> rp = align_profiles(rec, opt.replicate->profiles);
    for (std::size_t s = 0; s < bp.size() && s < rp.size(); ++s)
      for (std::size_t k = 0; k < bp[s].z_sim.size() && k < rp[s].z_sim.size(); ++k) {
        const double d = rp[s].z_sim[k] - bp[s].z_sim[k];
        if (std::isfinite(d)) { s2 += d * d; ++cnt; }
      }
    if (cnt >= 8) {
      const double m = rec.conditions.noise_profile.value_or(0.0);
      sp = std::max(sp, std::sqrt(s2 / static_cast<double>(cnt) + m * m));
    }
  }
  ctx.sigma_p = std::max(sp, 1e-6);
  if (mp.y.size() >= 8) {
    const NoiseEstimate pe = estimate_noise(mp.residual);
    ctx.rho_p = pe.rho;
    // the systematic residual's profile blocks: the correlation of the noise alone, from the
    // scatter between stations where there are several (the averaged residual's own estimate
    // takes a smooth systematic difference for correlation), else the averaged residual's
    const NoiseEstimate sc = station_scatter_correlation(bp);
    ctx.rho_p_up = sc.rho >= 0 ? sc.rho_upper() : pe.rho_upper();
  }
  ctx.rho_f_up = nf.rho_upper();
  ctx.block_f = block_length(std::clamp(ctx.rho_f_up, 0.0, 0.98), opt.block_correlation_lengths);
  ctx.block_p = block_length(std::clamp(ctx.rho_p_up, 0.0, 0.98), opt.block_correlation_lengths);
  D.block_force = ctx.block_f;
  D.block_profile = ctx.block_p;
  D.sigma_force = ctx.sigma_f;
  D.sigma_profile = ctx.sigma_p;
  D.rho_force = ctx.rho_f;
  // halves
  const FitHeldOutSplit split = split_fit_heldout(rec, opt.travel_blocks);
  {
    std::set<std::size_t> fit_rows(split.fit_samples.begin(), split.fit_samples.end());
    ctx.halves.force_fit.resize(ctx.base_force.size());
    for (std::size_t k = 0; k < ctx.base_force.size(); ++k)
      ctx.halves.force_fit[k] = fit_rows.count(ctx.base_force.first_index + k) ? 1 : 0;
    std::vector<char> st_fit(bp.size(), 0);
    for (std::size_t s = 0; s < bp.size(); ++s)
      for (double x : split.fit_stations)
        if (std::abs(x - bp[s].station_x) <= limits::kStationTolerance) st_fit[s] = 1;
    ctx.halves.point_fit.resize(ctx.z_rec.size());
    for (std::size_t k = 0; k < ctx.z_rec.size(); ++k) {
      ctx.halves.point_fit[k] = st_fit[ctx.point_station[k]];
      if (!st_fit[ctx.point_station[k]]) ctx.halves.have_held_profile = true;
    }
  }
  D.fit_before = summarize(rec, D.base, ctx, cur);
  D.located_base = locate(rec, D.base, ctx.sigma_p, known_noise ? &nf : nullptr, opt.locate);
  D.log.push_back("base: chi2 " + fmt(D.fit_before.chi2, 5) + ", draft residual RMS " + fmt(D.fit_before.rms_fx) +
                  " N, profile residual RMS " + fmt(1e3 * D.fit_before.rms_profile) + " mm; noise sd " +
                  fmt(ctx.sigma_f) + " N (rho " + fmt(ctx.rho_f, 2) + "), " + fmt(1e3 * ctx.sigma_p) + " mm" +
                  (ens ? " (from the spread of the base model's " + std::to_string(D.ensemble) + " realizations on bins of different seeds)"
                   : opt.replicate ? " (from a replicate of the base model on a bin of another seed)"
                                   : " (from the base residual itself)"));

  std::vector<const CandidateSpec*> pool;
  for (const CandidateSpec& c : candidates) pool.push_back(&c);
  SimResult cur_result = D.base;
  Located located = D.located_base;
  std::vector<std::pair<const CandidateSpec*, std::map<std::string, double>>> acc_specs;   // of D.accepted
  std::vector<std::pair<std::vector<double>, std::vector<double>>> changes;                // of D.accepted: fx, z

  for (int round = 0; round < opt.max_rounds && !pool.empty(); ++round) {
    bool only_evidence = false;
    if (!anything(located)) {
      std::string ev;
      for (const CandidateSpec* c : pool)
        if (!c->evidence.empty()) ev += (ev.empty() ? "" : "; ") + c->effect + ": " + c->evidence;
      if (ev.empty()) {
        D.log.push_back("round " + std::to_string(round + 1) + ": no significant mismatch left; stop");
        break;
      }
      D.log.push_back("round " + std::to_string(round + 1) +
                      ": no significant mismatch located; trying what the recording itself points to (" + ev + ")");
      only_evidence = true;
    }
    // 3. screen
    struct Screened {
      const CandidateSpec* c;
      std::map<std::string, double> fixed;
      Samples probe;
      SimResult probe_result;
      double a = 0, share = 0;
      double probe_value = 0;   // the magnitude it was screened at
    };
    std::vector<Screened> ok;
    std::vector<const CandidateSpec*> keep;
    for (const CandidateSpec* c : pool) {
      if (only_evidence && c->evidence.empty()) {
        keep.push_back(c);   // not tried this round, not rejected
        continue;
      }
      std::map<std::string, double> fixed = c->fixed;
      double probe = c->probe;
      if (c->place) {
        const std::string why = c->place(located, fixed, probe);
        if (!why.empty()) {
          D.rejected.push_back({c->effect, why, 0});
          continue;
        }
      }
      EffectSetting e{c->effect, fixed};
      e.params[c->magnitude] = probe;
      std::vector<EffectSetting> with = current;
      with.push_back(e);
      Screened s{c, fixed, {}, {}, 0, 0, probe};
      s.probe = ctx.run(with, &s.probe_result);
      const std::vector<char> mask = ctx.mask_of({&cur, &s.probe});
      double rs = 0, ss = 0, rr = 0;
      for (std::size_t k = 0; k < cur.fx.size(); ++k) {
        const double r = (ctx.base_force.fx_rec[k] - cur.fx[k]) / ctx.sigma_f;
        const double d = (s.probe.fx[k] - cur.fx[k]) / ctx.sigma_f;
        rs += r * d; ss += d * d; rr += r * r;
      }
      for (std::size_t k = 0; k < cur.z.size(); ++k) {
        if (!mask[k]) continue;
        const double r = (ctx.z_rec[k] - cur.z[k]) / ctx.sigma_p;
        const double d = (s.probe.z[k] - cur.z[k]) / ctx.sigma_p;
        rs += r * d; ss += d * d; rr += r * r;
      }
      // the residual's pure-noise part cannot be explained: share of the excess over noise
      const double noise = ctx.n_raw(-1, mask);
      const double excess = std::max(rr - noise, 1e-12);
      s.a = ss > 0 ? rs / ss : 0;
      s.share = ss > 0 && rs > 0 ? std::min(1.0, rs * rs / ss / excess) : 0;
      D.log.push_back("screen " + c->effect + " at " + c->magnitude + " = " + fmt(probe) + ": explains " +
                      fmt(100 * s.share, 3) + " % of the excess residual (scale " + fmt(s.a, 3) + ")");
      if (s.a <= 0) {
        D.rejected.push_back({c->effect, "its change points away from the recording (first-order scale " + fmt(s.a, 3) + ")", s.share});
        continue;
      }
      if (s.share < opt.min_explained) {
        D.rejected.push_back({c->effect, "explains only " + fmt(100 * s.share, 2) + " % of the located residual", s.share});
        continue;
      }
      ok.push_back(std::move(s));
      keep.push_back(c);
    }
    pool = keep;
    if (ok.empty()) {
      D.log.push_back("round " + std::to_string(round + 1) + ": no candidate left after screening; stop");
      break;
    }
    std::stable_sort(ok.begin(), ok.end(), [](const Screened& u, const Screened& v) { return u.share > v.share; });

    // 4-5. fit the best ranked (the top fit_top of them, to tell apart effects whose first-order
    // signatures are alike), test each, accept the passing one with the lowest fit-half chi2
    struct Outcome {
      const Screened* s = nullptr;
      bool pass = false;
      std::string why;
      AcceptedEffect A;
      Samples m;
      SimResult r;
      double fit_chi2 = 0;
      std::vector<double> change_fx, change_z;   // what the fitted effect changed (samples; NaN where no profile value)
    };
    std::vector<Outcome> outcomes;
    for (std::size_t rank = 0; rank < ok.size() && static_cast<int>(rank) < std::max(1, opt.fit_top); ++rank) {
      const Screened& s = ok[rank];
      const CandidateSpec& c = *s.c;
      auto setting_at = [&](double p) {
        EffectSetting e{c.effect, s.fixed};
        e.params[c.magnitude] = p;
        return e;
      };
      std::vector<Eval> seed;
      seed.push_back({c.none, cur, cur_result});
      seed.push_back({s.probe_value, s.probe, s.probe_result});
      const double p0 = std::clamp(c.none + s.a * (s.probe_value - c.none), c.lower, c.upper);
      const Fit1D F = fit_magnitude(ctx, current, c, s.fixed, std::move(seed), p0, cur, opt.max_fit_evaluations);
      const Eval& best = F.ev[F.best];
      const double sd = F.sd;
      const std::vector<Eval>& ev = F.ev;
      const int k_params = 1 + static_cast<int>(s.fixed.size() - c.fixed.size());   // placed ones count
      const std::vector<char> mask = ctx.mask_of({&cur, &best.m});
      const double fit_base = ctx.chi2(cur, 1, mask), fit_ext = ctx.chi2(best.m, 1, mask);
      const double held_base = ctx.chi2(cur, 0, mask), held_ext = ctx.chi2(best.m, 0, mask);
      const double ne_fit = ctx.n_eff(1, mask), ne_held = ctx.n_eff(0, mask);
      NestedFTest ft, ht;
      if (best.p != c.none && fit_ext > 0 && ne_fit > k_params + 1) ft = nested_f_test(fit_base, fit_ext, 0, k_params, ne_fit);
      if (best.p != c.none && held_ext > 0 && ne_held > k_params + 1) ht = nested_f_test(held_base, held_ext, 0, k_params, ne_held);
      // step 5b: the held-out systematic residual, base and fitted on the same blocks
      const Context::SysSelection hs = ctx.select(0, mask);
      const Context::SysBlocks hb = ctx.blocks(hs, cur), hm = ctx.same(hb, hs, best.m);
      const SystematicFallTest fall = systematic_fall_test({&hb.force, &hb.profile}, {&hm.force, &hm.profile});
      D.log.push_back(c.effect + ": fitted " + c.magnitude + " = " + fmt(best.p, 4) + " " + c.unit + " (sd " + fmt(sd, 2) +
                      ") with " + std::to_string(ev.size() - 2) + " simulations; fit half chi2 " + fmt(fit_base, 5) +
                      " -> " + fmt(fit_ext, 5) + " (F p = " + fmt(ft.p_value, 3) + "); held-out systematic chi2 over " +
                      std::to_string(fall.blocks) + " blocks " + fmt(fall.chi2_base, 4) + " -> " + fmt(fall.chi2_model, 4) +
                      " (z = " + fmt(fall.z, 3) + ", p = " + fmt(fall.p_value, 3) + "); held-out raw chi2 " +
                      fmt(held_base, 5) + " -> " + fmt(held_ext, 5) + " (F p = " + fmt(ht.p_value, 3) + ", not a criterion)");
      Outcome o;
      o.s = &s;
      const bool held_ok = best.p != c.none && fall.fall > 0 && fall.p_value < opt.alpha;
      o.pass = ft.p_value < opt.alpha && held_ok;
      if (ft.p_value >= opt.alpha) o.why = "the improvement on the fit half is not significant (F test p = " + fmt(ft.p_value, 3) + ")";
      else if (!(fall.fall > 0))
        o.why = "it does not hold on held-out data (systematic chi2 " + fmt(fall.chi2_base, 4) + " -> " + fmt(fall.chi2_model, 4) +
                " over " + std::to_string(fall.blocks) + " blocks)";
      else if (!o.pass)
        o.why = "the fall of the held-out systematic residual is not significant (chi2 " + fmt(fall.chi2_base, 4) + " -> " +
                fmt(fall.chi2_model, 4) + " over " + std::to_string(fall.blocks) + " blocks, z = " + fmt(fall.z, 3) +
                ", p = " + fmt(fall.p_value, 3) + ")";
      o.A.heldout_fall = fall;
      o.change_fx.resize(best.m.fx.size());
      for (std::size_t k = 0; k < best.m.fx.size(); ++k) o.change_fx[k] = best.m.fx[k] - cur.fx[k];
      o.change_z.resize(best.m.z.size());
      for (std::size_t k = 0; k < best.m.z.size(); ++k) o.change_z[k] = best.m.z[k] - cur.z[k];
      o.A.setting = setting_at(best.p);
      o.A.describe = c.describe;
      o.A.magnitude = c.magnitude;
      o.A.unit = c.unit;
      o.A.value = best.p;
      o.A.sd = sd;
      o.A.p_fit = ft.p_value;
      o.A.p_heldout = fall.p_value;
      o.A.chi2_before = ctx.chi2(cur, -1, mask);
      o.A.chi2_after = ctx.chi2(best.m, -1, mask);
      o.m = best.m;
      o.r = best.r;
      o.fit_chi2 = fit_ext;
      outcomes.push_back(std::move(o));
    }
    const Outcome* win = nullptr;
    for (const Outcome& o : outcomes)
      if (o.pass && (!win || o.A.heldout_fall.chi2_model < win->A.heldout_fall.chi2_model)) win = &o;
    bool accepted_any = false;
    for (const Outcome& o : outcomes) {
      if (&o == win) continue;
      if (!o.pass) {
        D.rejected.push_back({o.s->c->effect, o.why, o.s->share});
        pool.erase(std::remove(pool.begin(), pool.end(), o.s->c), pool.end());
      }
      // a passing runner-up stays in the pool: it is screened again against the new model
    }
    if (win) {
      D.log.push_back("accept " + win->s->c->effect + " (lowest held-out systematic chi2 of the " + std::to_string(outcomes.size()) +
                      " fitted)");
      D.accepted.push_back(win->A);
      changes.push_back({win->change_fx, win->change_z});
      current.push_back(win->A.setting);
      cur = win->m;
      cur_result = win->r;
      pool.erase(std::remove(pool.begin(), pool.end(), win->s->c), pool.end());
      acc_specs.push_back({win->s->c, win->s->fixed});
      accepted_any = true;
      // joint refinement: an effect fitted first may have absorbed part of a later one (their
      // signatures overlap); two sweeps of one-dimensional refits of every accepted magnitude
      // with the others held at their current values
      if (acc_specs.size() >= 2) {
        for (int sweep = 0; sweep < 2; ++sweep)
          for (std::size_t i = 0; i < acc_specs.size(); ++i) {
            const CandidateSpec& c = *acc_specs[i].first;
            AcceptedEffect& A = D.accepted[i];
            std::vector<EffectSetting> others;
            for (std::size_t j = 0; j < D.accepted.size(); ++j)
              if (j != i) others.push_back(D.accepted[j].setting);
            double step = std::isfinite(A.sd) ? std::max(3 * A.sd, 0.05 * std::abs(A.value - c.none)) : 0.1 * std::abs(A.value - c.none);
            if (!(step > 0)) step = 0.05 * (c.upper - c.lower);
            std::vector<Eval> seed;
            seed.push_back({A.value, cur, cur_result});
            const double p_next = std::clamp(A.value + step, c.lower, c.upper);
            const Fit1D F = fit_magnitude(ctx, others, c, acc_specs[i].second, std::move(seed), p_next, cur, 3);
            const Eval& b = F.ev[F.best];
            if (b.p != A.value) {
              D.log.push_back("refine " + c.effect + ": " + c.magnitude + " " + fmt(A.value, 4) + " -> " + fmt(b.p, 4));
              A.value = b.p;
              A.setting.params[c.magnitude] = b.p;
              cur = b.m;
              cur_result = b.r;
            }
            if (std::isfinite(F.sd)) A.sd = F.sd;
          }
        current.clear();
        for (const AcceptedEffect& a : D.accepted) current.push_back(a.setting);
      }
    }
    if (!accepted_any) {
      D.log.push_back("round " + std::to_string(round + 1) + ": nothing accepted; stop");
      break;
    }
    located = locate(rec, cur_result, ctx.sigma_p, known_noise ? &nf : nullptr, opt.locate);
  }
  // 6. what no candidate explains: the mismatch located against the final model. An accepted
  // effect that acts there moved the model toward the recording without explaining the mismatch:
  // withdrawn, and the model without it located again
  auto acts_on = [&](const std::pair<std::vector<double>, std::vector<double>>& ch, const Located& L, std::string& where) {
    char buf[320];
    for (const Region& r : L.force.regions) {
      double sum = 0;
      std::size_t n = 0;
      for (std::size_t k = r.first; k <= r.last && k < ch.first.size(); ++k) { sum += ch.first[k]; ++n; }
      if (n == 0) continue;
      NoiseEstimate ne;
      ne.sigma = ctx.sigma_f;
      ne.rho = std::clamp(ctx.rho_f_up, 0.0, 0.98);
      const double sdm = std::sqrt(variance_of_mean(ne, n));
      if (std::abs(sum / n) >= opt.act_z * sdm) {
        std::snprintf(buf, sizeof buf,
                      "it changes the draft between x = %.3g and %.3g m by %+.4g N (%.3g sd of that mean), but the recording "
                      "still differs from the model with it there by %+.4g N (z = %.3g)",
                      r.from, r.to, sum / n, std::abs(sum / n) / sdm, r.mean_residual, r.z);
        where = buf;
        return true;
      }
    }
    for (const Region& r : L.profile.regions) {
      double sum = 0;
      std::size_t n = 0;
      std::set<int> st;
      for (std::size_t k = 0; k < ch.second.size(); ++k)
        if (ctx.point_y[k] >= r.from - 1e-9 && ctx.point_y[k] <= r.to + 1e-9 && std::isfinite(ch.second[k])) {
          sum += ch.second[k];
          ++n;
          st.insert(ctx.point_station[k]);
        }
      if (n == 0) continue;
      NoiseEstimate ne;
      ne.sigma = ctx.sigma_p;
      ne.rho = std::clamp(ctx.rho_p_up, 0.0, 0.98);
      const double ns = static_cast<double>(st.size());
      const double sdm = std::sqrt(variance_of_mean(ne, std::max<std::size_t>(1, n / st.size())) / ns);
      if (std::abs(sum / n) >= opt.act_z * sdm) {
        std::snprintf(buf, sizeof buf,
                      "it changes the surface between y = %.3g and %.3g m by %+.3g mm (%.3g sd of that mean), but the recording "
                      "still differs from the model with it there by %+.3g mm (z = %.3g)",
                      r.from, r.to, 1e3 * sum / n, std::abs(sum / n) / sdm, r.mean_residual_mm(), r.z);
        where = buf;
        return true;
      }
    }
    return false;
  };
  while (anything(located) && !D.accepted.empty()) {
    std::vector<std::size_t> out;
    std::vector<std::string> whys;
    for (std::size_t i = 0; i < D.accepted.size(); ++i) {
      std::string where;
      if (acts_on(changes[i], located, where)) {
        out.push_back(i);
        whys.push_back(where);
      }
    }
    if (out.empty()) break;
    for (std::size_t j = out.size(); j-- > 0;) {
      const std::size_t i = out[j];
      const AcceptedEffect& a = D.accepted[i];
      const std::string why = "withdrawn: fitted at " + a.magnitude + " = " + fmt(a.value, 4) +
                              " and significant on both halves, but it does not explain the mismatch where it acts: " + whys[j];
      D.log.push_back(a.setting.name + ": " + why);
      D.rejected.push_back({a.setting.name, why, 0});
      D.withdrawn.push_back(a.setting.name);
      D.accepted.erase(D.accepted.begin() + static_cast<std::ptrdiff_t>(i));
      changes.erase(changes.begin() + static_cast<std::ptrdiff_t>(i));
    }
    current.clear();
    for (const AcceptedEffect& a : D.accepted) current.push_back(a.setting);
    if (current.empty()) {
      cur_result = D.base;
      cur = ctx.samples_of(D.base);
    } else {
      cur = ctx.run(current, &cur_result);
    }
    located = locate(rec, cur_result, ctx.sigma_p, known_noise ? &nf : nullptr, opt.locate);
  }
  D.unexplained = located;
  if (anything(located))
    D.log.push_back("located but unexplained: " + std::to_string(located.force.regions.size()) + " draft range(s) and " +
                    std::to_string(located.profile.regions.size()) + " profile band(s) still differ from the final model");
  D.final_model = cur_result;
  D.fit_after = summarize(rec, cur_result, ctx, cur);
  D.simulations = ctx.simulations + (ens || opt.replicate ? 1 : 0);   // the replicate (or the base ensemble) counts
  D.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
              (ens ? opt.ensemble_seconds : opt.replicate_seconds);
  return D;
}

namespace {
nlohmann::json region_json(const Region& r, bool profile) {
  nlohmann::json j = {{profile ? "y_from_m" : "x_from_m", r.from},
                      {profile ? "y_to_m" : "x_to_m", r.to},
                      {"z_score", r.z},
                      {"p_adjusted", r.p_adjusted}};
  if (profile) {
    j["mean_residual_mm"] = r.mean_residual_mm();
    j["surface_z_min_m"] = r.z_min;
    j["surface_z_max_m"] = r.z_max;
  } else {
    j["mean_residual_N"] = r.mean_residual;
    j["relative_percent"] = std::isfinite(r.relative) ? nlohmann::json(r.relative_percent()) : nlohmann::json(nullptr);
  }
  return j;
}
nlohmann::json sys_json(const SystematicResidual& s, double scale) {
  return {{"systematic", scale * s.rms}, {"raw_block_rms", scale * s.raw_rms}, {"noise_block_rms", scale * s.noise_rms},
          {"chi2", s.chi2}, {"blocks", s.blocks}, {"p_noise", s.p_noise}};
}
nlohmann::json fit_json(const FitSummary& f) {
  return {{"rms_draft_N", f.rms_fx}, {"rms_vertical_N", f.rms_fz}, {"rms_profile_mm", 1e3 * f.rms_profile},
          {"chi2", f.chi2}, {"force_samples", f.n_force}, {"profile_points", f.n_profile},
          {"systematic_draft_N", sys_json(f.sys_fx, 1)}, {"systematic_profile_mm", sys_json(f.sys_profile, 1e3)},
          {"heldout_systematic_draft_N", sys_json(f.sys_fx_held, 1)},
          {"heldout_systematic_profile_mm", sys_json(f.sys_profile_held, 1e3)},
          {"heldout_systematic_pooled", {{"chi2", f.sys_held.chi2}, {"blocks", f.sys_held.blocks}, {"p_noise", f.sys_held.p_noise}}}};
}
std::string layer_sentence(const std::map<std::string, double>& ld) {
  double tot = 0;
  for (const auto& [k, v] : ld) tot += std::abs(v);
  if (!(tot > 0)) return "";
  std::string best;
  double bv = -1;
  for (const auto& [k, v] : ld)
    if (std::abs(v) > bv) { bv = std::abs(v); best = k; }
  return "; in the model the draft is carried " + fmt(100 * bv / tot, 2) + " % by the " + best + " layer";
}
}  // namespace

std::string diagnosis_verdict(const Diagnosis& d) {
  const bool located = !d.located_base.force.regions.empty() || !d.located_base.profile.regions.empty();
  const std::size_t nu = d.unexplained.force.regions.size() + d.unexplained.profile.regions.size();
  std::string names;
  for (const AcceptedEffect& a : d.accepted) names += (names.empty() ? "" : ", ") + a.setting.name;
  if (!located && d.accepted.empty()) return "no mismatch beyond the noise was located; nothing is accepted.";
  std::string v;
  if (!d.accepted.empty()) v = "explained by " + names + (nu ? "; " : ".");
  if (nu) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "located but unexplained: %zu mismatch%s (%zu in the draft, %zu in the profile) remain%s, and no "
                  "candidate explains %s",
                  nu, nu == 1 ? "" : "es", d.unexplained.force.regions.size(), d.unexplained.profile.regions.size(),
                  nu == 1 ? "s" : "", nu == 1 ? "it" : "them");
    v += buf;
    v += d.accepted.empty() ? "; nothing is accepted." : ".";
  } else if (d.accepted.empty()) {
    v = "the located mismatch does not stand against the held-out data; nothing is accepted.";
  }
  return v;
}

std::string diagnosis_json(const Recording& rec, const Diagnosis& d) {
  nlohmann::json j;
  j["recording"] = rec.conditions.name;
  // the draft's regions, then the profile's, each with its kind
  auto regions = [](const auto& located) {
    nlohmann::json a = nlohmann::json::array();
    for (const Region& r : located.force.regions) {
      auto e = region_json(r, false);
      e["kind"] = "draft along travel";
      a.push_back(e);
    }
    for (const Region& r : located.profile.regions) {
      auto e = region_json(r, true);
      e["kind"] = "surface profile across the track";
      a.push_back(e);
    }
    return a;
  };
  j["mismatches"] = regions(d.located_base);
  j["layer_draft_base_N"] = d.located_base.layer_draft_sim;
  nlohmann::json acc = nlohmann::json::array();
  for (const AcceptedEffect& a : d.accepted)
    acc.push_back({{"effect", a.setting.name}, {"parameters", a.setting.params}, {"fitted", a.magnitude},
                   {"value", a.value}, {"sd", std::isfinite(a.sd) ? nlohmann::json(a.sd) : nlohmann::json(nullptr)},
                   {"unit", a.unit}, {"p_fit", a.p_fit}, {"p_heldout", a.p_heldout},
                   {"chi2_before", a.chi2_before}, {"chi2_after", a.chi2_after},
                   {"heldout_systematic_fall", {{"chi2_before", a.heldout_fall.chi2_base}, {"chi2_after", a.heldout_fall.chi2_model},
                                                {"blocks", a.heldout_fall.blocks}, {"z", a.heldout_fall.z},
                                                {"p", a.heldout_fall.p_value}}}});
  j["accepted_effects"] = acc;
  nlohmann::json rej = nlohmann::json::array();
  for (const RejectedEffect& r : d.rejected) rej.push_back({{"effect", r.effect}, {"why", r.why}, {"explained", r.explained}});
  j["rejected_effects"] = rej;
  j["unexplained_mismatches"] = regions(d.unexplained);
  j["withdrawn_effects"] = d.withdrawn;
  j["verdict"] = diagnosis_verdict(d);
  j["systematic_blocks"] = {{"draft_samples_per_block", d.block_force}, {"profile_points_per_block", d.block_profile}};
  j["fit_before"] = fit_json(d.fit_before);
  j["fit_after"] = fit_json(d.fit_after);
  j["noise"] = {{"draft_sd_N", d.sigma_force},
                {"draft_rho", d.rho_force},
                {"profile_sd_mm", 1e3 * d.sigma_profile},
                {"estimated_from", d.ensemble > 1 ? "ensemble" : d.noise_from_replicate ? "replicate" : "residual"}};
  j["simulations"] = d.simulations;
  j["runs_per_simulation"] = d.ensemble;
  j["dem_runs"] = d.simulations * d.ensemble;
  j["seconds"] = d.seconds;
  j["log"] = d.log;
  return j.dump(2) + "\n";
}

std::string diagnosis_report_md(const Recording& rec, const Diagnosis& d) {
  std::ostringstream os;
  os << "# Diagnosis of \"" << rec.conditions.name << "\"\n\n";
  os << "## Where the simulation disagrees\n\n";
  if (d.located_base.force.regions.empty() && d.located_base.profile.regions.empty())
    os << "Nowhere significant: the base model's draft and profiles agree with the recording within its noise "
       << "(draft sd " << fmt(d.sigma_force) << " N, profile sd " << fmt(1e3 * d.sigma_profile) << " mm"
       << (d.ensemble > 1 ? ", the scatter of one soil bin about the mean of the base model's " + std::to_string(d.ensemble) +
                                 " bins plus measurement noise"
           : d.noise_from_replicate ? std::string(", the scatter between two soil bins of the base model plus measurement noise")
                                    : std::string())
       << ").\n";
  for (const Region& r : d.located_base.force.regions)
    os << "- The draft force is " << fmt(std::abs(r.relative_percent()), 3) << " % " << (r.mean_residual > 0 ? "higher" : "lower")
       << " in the recording than in the model between x = " << fmt(r.from) << " and " << fmt(r.to) << " m ("
       << fmt(r.mean_residual, 4) << " N, z = " << fmt(r.z) << ", adjusted p = " << fmt(r.p_adjusted, 2) << ")"
       << layer_sentence(d.located_base.layer_draft_sim) << ".\n";
  for (const Region& r : d.located_base.profile.regions)
    os << "- The surface is " << fmt(std::abs(r.mean_residual_mm())) << " mm " << (r.mean_residual > 0 ? "higher" : "lower")
       << " in the recording between y = " << fmt(r.from) << " and " << fmt(r.to) << " m (surface between z = "
       << fmt(1e3 * r.z_min) << " and " << fmt(1e3 * r.z_max) << " mm; z = " << fmt(r.z) << ").\n";
  os << "\n**Verdict:** " << diagnosis_verdict(d) << "\n";
  os << "\n## What explains it\n\n";
  if (d.accepted.empty()) os << "No candidate effect improves the fit significantly on both halves of the data.\n";
  for (const AcceptedEffect& a : d.accepted) {
    os << "- **" << a.describe << "** (`" << a.setting.name << "`): " << a.magnitude << " = " << fmt(a.value, 4);
    if (std::isfinite(a.sd)) os << " ± " << fmt(a.sd, 2);
    if (a.unit != "-" && !a.unit.empty()) os << " " << a.unit;
    for (const auto& [k, v] : a.setting.params)
      if (k != a.magnitude) os << ", " << k << " = " << fmt(v, 4);
    os << ". Chi-square " << fmt(a.chi2_before, 5) << " → " << fmt(a.chi2_after, 5) << " (F test p = " << fmt(a.p_fit, 2)
       << " on the fit half); held-out systematic residual: chi-square of the block means " << fmt(a.heldout_fall.chi2_base, 4)
       << " → " << fmt(a.heldout_fall.chi2_model, 4) << " on " << a.heldout_fall.blocks << " blocks (z = " << fmt(a.heldout_fall.z, 3)
       << ", p = " << fmt(a.p_heldout, 2) << ").\n";
  }
  if (d.ensemble > 1)
    os << "\nEvery model here is the mean of " << d.ensemble << " runs on " << d.ensemble
       << " bins of different seeds (the recording is one realization, so its own scatter, about "
       << fmt(d.sigma_force / std::sqrt(1 + 1.0 / d.ensemble)) << " N a sample, stays in every residual).\n";
  os << "\nDraft residual RMS " << fmt(d.fit_before.rms_fx, 4) << " N → " << fmt(d.fit_after.rms_fx, 4)
     << " N; profile residual RMS " << fmt(1e3 * d.fit_before.rms_profile) << " mm → " << fmt(1e3 * d.fit_after.rms_profile)
     << " mm (raw: reported, never the criterion; it cannot fall below one realization's own scatter).\n";
  os << "\nSystematic residual (block means of the residual over blocks of " << d.block_force << " draft samples and "
     << d.block_profile << " points of the station-averaged profile, several correlation lengths of the noise, net of "
     << "their expected noise): draft " << fmt(d.fit_before.sys_fx.rms, 4) << " N → " << fmt(d.fit_after.sys_fx.rms, 4)
     << " N over all the data, " << fmt(d.fit_before.sys_fx_held.rms, 4) << " N → " << fmt(d.fit_after.sys_fx_held.rms, 4)
     << " N on the held-out half; profile " << fmt(1e3 * d.fit_before.sys_profile.rms) << " mm → "
     << fmt(1e3 * d.fit_after.sys_profile.rms) << " mm, held-out " << fmt(1e3 * d.fit_before.sys_profile_held.rms) << " mm → "
     << fmt(1e3 * d.fit_after.sys_profile_held.rms) << " mm. Held-out block means against their noise: chi-square "
     << fmt(d.fit_before.sys_held.chi2, 4) << " → " << fmt(d.fit_after.sys_held.chi2, 4) << " on " << d.fit_after.sys_held.blocks
     << " blocks (noise alone: p = " << fmt(d.fit_before.sys_held.p_noise, 2) << " → " << fmt(d.fit_after.sys_held.p_noise, 2)
     << ").\n";
  if (!d.unexplained.force.regions.empty() || !d.unexplained.profile.regions.empty()) {
    os << "\n## Located but unexplained\n\n"
       << "These mismatches remain against the final model, and no candidate explains them (none is fitted to them: "
       << "a candidate that only moves the model toward the recording is not an explanation):\n\n";
    for (const Region& r : d.unexplained.force.regions)
      os << "- The draft force is " << fmt(std::abs(r.relative_percent()), 3) << " % " << (r.mean_residual > 0 ? "higher" : "lower")
         << " in the recording between x = " << fmt(r.from) << " and " << fmt(r.to) << " m (" << fmt(r.mean_residual, 4)
         << " N, z = " << fmt(r.z) << ").\n";
    for (const Region& r : d.unexplained.profile.regions)
      os << "- The surface is " << fmt(std::abs(r.mean_residual_mm())) << " mm " << (r.mean_residual > 0 ? "higher" : "lower")
         << " in the recording between y = " << fmt(r.from) << " and " << fmt(r.to) << " m (surface between z = "
         << fmt(1e3 * r.z_min) << " and " << fmt(1e3 * r.z_max) << " mm; z = " << fmt(r.z) << ").\n";
    os << "\nEvery candidate tried, and why it does not explain them: see the next section.\n";
  }
  os << "\n## Candidates not accepted\n\n";
  if (d.rejected.empty()) os << "None.\n";
  for (const RejectedEffect& r : d.rejected) os << "- `" << r.effect << "`: " << r.why << ".\n";
  os << "\n## Cost\n\n" << d.simulations << " simulations";
  if (d.ensemble > 1)
    os << ", each the mean of " << d.ensemble << " runs on the same " << d.ensemble << " bins of different seeds ("
       << d.simulations * d.ensemble << " DEM runs)";
  os << " in " << fmt(d.seconds, 4) << " s.\n\n## Decisions\n\n";
  for (const std::string& l : d.log) os << "- " << l << "\n";
  return os.str();
}

}  // namespace diagnosis
