#pragma once
// The state a diagnosis works on and the helpers of its stages (diagnosis/diagnose.cpp): the
// model's values on the recording's samples, the fit and held-out halves, the noise and block
// sizes, the systematic residual's blocks, the located mismatch and the one-dimensional magnitude
// fit. Internal to diagnosis/ (diagnose.cpp and diagnose_context.cpp).
#include <cmath>
#include <initializer_list>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/systematic.hpp"

namespace diagnosis::detail {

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

// Ensemble mode's noise (DiagnosisOptions::ensemble): the draft's residual noise and the profile
// point noise from the K members' spread about their mean.
struct EnsembleNoise {
  NoiseEstimate force;      // of recording - mean (sigma includes (1 + 1/K) and the measurement noise)
  double profile = kNaN;    // m, one point's residual sd (NaN: fewer than 8 points)
};

FitSummary summarize(const Recording& rec, const SimResult& r, const Context& ctx, const Samples& s);
// sd of one profile point's residual from the scatter between stations (NaN with fewer than two
// stations on a grid), and the correlation of that scatter along y.
double station_scatter_sd(const std::vector<AlignedProfile>& ps);
NoiseEstimate station_scatter_correlation(const std::vector<AlignedProfile>& ps);
// force_noise: the draft residual's noise when it is known (from a replicate), else null and
// estimated from the residual.
Located locate(const Recording& rec, const SimResult& r, double sigma_point, const NoiseEstimate* force_noise,
               const LocateOptions& o);
bool anything(const Located& L);
// Fits one magnitude p of effect `c` (its other parameters `fixed`) with the effects `others` on,
// by successive parabolic interpolation of the fit-half chi-square against `ref` (the model the
// mask is taken with), starting from the evaluations in `seed` and the first trial p_next.
Fit1D fit_magnitude(Context& ctx, const std::vector<EffectSetting>& others, const CandidateSpec& c,
                    const std::map<std::string, double>& fixed, std::vector<Eval> seed, double p_next,
                    const Samples& ref, int max_evals);
EnsembleNoise ensemble_noise(const Recording& rec, const std::vector<SimResult>& members, const SimResult& mean);

}  // namespace diagnosis::detail
