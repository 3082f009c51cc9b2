#include "diagnosis/diagnose.hpp"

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

namespace diagnosis {

using namespace detail;

namespace {

// What a diagnosis carries from one stage to the next.
struct Search {
  const Recording& rec;
  const DiagnosisOptions& opt;
  Diagnosis& D;
  Context ctx;
  bool ens = false;           // the base model is an ensemble's mean
  bool known_noise = false;   // the noise comes from an ensemble or a replicate, not the residual
  NoiseEstimate nf;           // the draft residual's noise
  std::vector<AlignedProfile> bp;       // the base model's profiles at the recording's stations
  std::vector<EffectSetting> current;   // the accepted effects' settings
  Samples cur;                          // the current model at the recording's samples
  SimResult cur_result;
  Located located;                      // the mismatch left against the current model
  std::vector<const CandidateSpec*> pool;   // the candidates still to try
  std::vector<std::pair<const CandidateSpec*, std::map<std::string, double>>> acc_specs;   // of D.accepted
  std::vector<std::pair<std::vector<double>, std::vector<double>>> changes;                // of D.accepted: fx, z

  Search(const Recording& r, const DiagnosisOptions& o, Diagnosis& d, Context c) : rec(r), opt(o), D(d), ctx(std::move(c)) {}

  void locate_again() { located = locate(rec, cur_result, ctx.sigma_p, known_noise ? &nf : nullptr, opt.locate); }
};

// A candidate after screening: its probe run and how much of the excess residual its change explains.
struct Screened {
  const CandidateSpec* c;
  std::map<std::string, double> fixed;
  Samples probe;
  SimResult probe_result;
  double a = 0, share = 0;
  double probe_value = 0;   // the magnitude it was screened at
};

// A fitted candidate with its tests on the fit half and the held-out half.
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

// 1. The base model (one run, or the mean of an ensemble) and the noise the residual is judged
// against: the draft's, one profile point's, their correlations and the systematic residual's
// block lengths.
void base_and_noise(Search& S) {
  const Recording& rec = S.rec;
  const DiagnosisOptions& opt = S.opt;
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  S.ens = opt.ensemble != nullptr;
  const bool ens = S.ens;
  if (ens && opt.ensemble->size() < 2) throw std::invalid_argument("diagnose: an ensemble needs at least 2 realizations");
  Samples& cur = S.cur;
  if (ens) {
    D.base = mean_result(*opt.ensemble);
    cur = ctx.samples_of(D.base);
    D.ensemble = static_cast<int>(opt.ensemble->size());
  } else {
    cur = ctx.run(S.current, &D.base);
  }
  ctx.base_force = align_force(rec, D.base.force);
  S.bp = align_profiles(rec, D.base.profiles);
  const std::vector<AlignedProfile>& bp = S.bp;
  for (std::size_t s = 0; s < bp.size(); ++s)
    for (std::size_t k = 0; k < bp[s].z_rec.size(); ++k) {
      ctx.z_rec.push_back(bp[s].z_rec[k]);
      ctx.point_station.push_back(static_cast<int>(s));
      ctx.point_y.push_back(bp[s].y[k]);
    }
  const EnsembleNoise en = ens ? ensemble_noise(rec, *opt.ensemble, D.base) : EnsembleNoise{};
  S.known_noise = ens || opt.replicate;
  const bool known_noise = S.known_noise;
  S.nf = ens ? en.force
             : opt.replicate ? force_noise_from_replicate(rec, ctx.base_force, align_force(rec, opt.replicate->force),
                                                          ForceComponent::fx)
                             : force_residual_noise(rec, ctx.base_force, ForceComponent::fx);
  const NoiseEstimate& nf = S.nf;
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
}

// 2. The fit and held-out halves (travel blocks and stations), the base model's fit and the
// mismatch located against it.
void halves_and_base_fit(Search& S) {
  const Recording& rec = S.rec;
  const DiagnosisOptions& opt = S.opt;
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  const std::vector<AlignedProfile>& bp = S.bp;
  const bool ens = S.ens, known_noise = S.known_noise;
  const NoiseEstimate& nf = S.nf;
  const Samples& cur = S.cur;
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

}

// 3. Screening: each candidate at its probe magnitude, against the current model; the ones that
// point toward the recording and explain enough of the excess residual, best first.
std::vector<Screened> screen(Search& S, bool only_evidence) {
  const DiagnosisOptions& opt = S.opt;
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  const Located& located = S.located;
  const std::vector<EffectSetting>& current = S.current;
  const Samples& cur = S.cur;
  std::vector<const CandidateSpec*>& pool = S.pool;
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
  std::stable_sort(ok.begin(), ok.end(), [](const Screened& u, const Screened& v) { return u.share > v.share; });
  return ok;
}

// 4. Fitting: the best ranked (the top fit_top of them, to tell apart effects whose first-order
// signatures are alike), each fitted and tested on the fit half and the held-out half.
std::vector<Outcome> fit_ranked(Search& S, const std::vector<Screened>& ok) {
  const DiagnosisOptions& opt = S.opt;
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  const std::vector<EffectSetting>& current = S.current;
  const Samples& cur = S.cur;
  const SimResult& cur_result = S.cur_result;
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
  return outcomes;
}

// Joint refinement: an effect fitted first may have absorbed part of a later one (their
// signatures overlap); two sweeps of one-dimensional refits of every accepted magnitude with the
// others held at their current values.
void refine_jointly(Search& S) {
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  auto& acc_specs = S.acc_specs;
  Samples& cur = S.cur;
  SimResult& cur_result = S.cur_result;
  std::vector<EffectSetting>& current = S.current;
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

// 5. Acceptance: the passing outcome with the lowest held-out systematic chi2 joins the model;
// failing ones leave the pool. False when none passed.
bool accept_best(Search& S, const std::vector<Outcome>& outcomes) {
  Diagnosis& D = S.D;
  std::vector<const CandidateSpec*>& pool = S.pool;
  auto& acc_specs = S.acc_specs;
  auto& changes = S.changes;
  std::vector<EffectSetting>& current = S.current;
  Samples& cur = S.cur;
  SimResult& cur_result = S.cur_result;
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
    if (acc_specs.size() >= 2) refine_jointly(S);
  }
  return accepted_any;
}

// 6. What no candidate explains: the mismatch located against the final model. An accepted
// effect that acts there moved the model toward the recording without explaining the mismatch:
// withdrawn, and the model without it located again
void withdraw_unexplaining(Search& S) {
  const DiagnosisOptions& opt = S.opt;
  Diagnosis& D = S.D;
  Context& ctx = S.ctx;
  Located& located = S.located;
  auto& changes = S.changes;
  std::vector<EffectSetting>& current = S.current;
  Samples& cur = S.cur;
  SimResult& cur_result = S.cur_result;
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
    S.locate_again();
  }
}

}  // namespace

Diagnosis diagnose(const Recording& rec, const Simulator& simulate, const std::vector<CandidateSpec>& candidates,
                   const DiagnosisOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Diagnosis D;
  Search S{rec, opt, D, Context{rec, simulate, {}, {}, {}, {}, 1, 1, 0, 0, 0, 0, 1, 1, {}, 0}};
  base_and_noise(S);
  halves_and_base_fit(S);
  for (const CandidateSpec& c : candidates) S.pool.push_back(&c);
  S.cur_result = D.base;
  S.located = D.located_base;
  for (int round = 0; round < opt.max_rounds && !S.pool.empty(); ++round) {
    bool only_evidence = false;
    if (!anything(S.located)) {
      std::string ev;
      for (const CandidateSpec* c : S.pool)
        if (!c->evidence.empty()) ev += (ev.empty() ? "" : "; ") + c->effect + ": " + c->evidence;
      if (ev.empty()) {
        D.log.push_back("round " + std::to_string(round + 1) + ": no significant mismatch left; stop");
        break;
      }
      D.log.push_back("round " + std::to_string(round + 1) +
                      ": no significant mismatch located; trying what the recording itself points to (" + ev + ")");
      only_evidence = true;
    }
    const std::vector<Screened> ok = screen(S, only_evidence);
    if (ok.empty()) {
      D.log.push_back("round " + std::to_string(round + 1) + ": no candidate left after screening; stop");
      break;
    }
    if (!accept_best(S, fit_ranked(S, ok))) {
      D.log.push_back("round " + std::to_string(round + 1) + ": nothing accepted; stop");
      break;
    }
    S.locate_again();
  }
  withdraw_unexplaining(S);
  const Context& ctx = S.ctx;
  const bool ens = S.ens;
  const Samples& cur = S.cur;
  const SimResult& cur_result = S.cur_result;
  const Located& located = S.located;
  D.unexplained = S.located;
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

}  // namespace diagnosis
