#pragma once
// The diagnosis loop of issue #7 (steps 1-4 of `trench-simulation diagnose`), independent of how
// a simulation is run: the caller hands in a Simulator (a function from a list of effect
// settings to a simulated force trace and station profiles; apps/ wires the trench run and the
// effects registry to it, tests wire closed-form toy models) and the candidate effects.
//
//  1. BASE. Simulate with no effect; align with the recording (diagnosis/residuals.hpp).
//  2. LOCATE. Significant travel ranges of the draft residual and lateral bands of the
//     station-averaged profile residual (locate_force_regions, locate_profile_bands).
//     Nothing located: only candidates with independent evidence in the recording
//     (CandidateSpec::evidence, e.g. a recorded speed off the nominal one) are tried; without
//     such a candidate the recording is explained within its noise and the loop stops.
//  3. SCREEN. Every candidate is simulated once at its probe setting. Its sensitivity
//     s = sim(probe) - sim(current) on the standardised samples (force / sigma_force,
//     profile / sigma_profile) explains the share (r.s)^2 / ((s.s)(r.r)) of the current
//     residual r to first order, at the scale a = (r.s)/(s.s) (a > 0: the recording lies on the
//     probe's side). Ranked by explained share; candidates with a <= 0 or a share below
//     min_explained are rejected here with that reason.
//  4. FIT the fit_top best-ranked candidates' magnitude parameters on the FIT half of the data
//     (split_fit_heldout: alternate stations and travel blocks): start from the linear estimate
//     p0 = p_none + a (p_probe - p_none), then a bracketed parabolic (successive parabolic
//     interpolation, Brent 1973 ch. 5 without the golden fallback) search over simulated
//     chi-square, at most max_fit_evaluations simulations. Uncertainty from the curvature of
//     the chi-square parabola at the optimum: sd = sqrt(2 / chi2''), inflated by
//     sqrt(n / n_eff) for the autocorrelation of the force noise.
//  5. ACCEPT when both hold: (a) the nested F test of current vs current + effect on the fit half
//     (n_eff from the AR(1) noise, its point estimate of rho; locating uses the upper bound) gives
//     p < alpha, and (b) on the HELD-OUT half, which the fit never saw, the SYSTEMATIC residual
//     falls significantly: the held-out draft's block means (travel blocks cut into blocks of
//     DiagnosisOptions::block_correlation_lengths correlation lengths of the noise, the upper
//     bound of its correlation) and the held-out stations' averaged profile's block means (the
//     same across the track), against their noise covariance, give systematic_fall_test's fall
//     > 0 and p < alpha (diagnosis/systematic.hpp: z = w_base.d / |d| is standard normal when
//     the effect explains nothing there, and the fall's p-value is exactly 1 - Phi(z)). The raw
//     held-out chi-square and its F test are logged, never the criterion (a raw residual cannot
//     fall below one realization's scatter). Otherwise rejected with the numbers. Of the fitted
//     candidates that pass, the one with the lowest held-out systematic chi-square (the fit
//     half's chi-square would favour the one that fits its noise best) joins the current model (a passing runner-up is screened again next round, against the new
//     model: collinear effects do not both get in); steps 2-5 repeat with the remaining
//     candidates until a round accepts nothing.
//  6. EXPLAINED OR NOT. When the loop stops, the mismatch located against the final model is
//     what no candidate explains. An accepted effect whose change acts on such a region (the
//     change's mean over the region at least act_z times the noise sd of that mean) moved the
//     model toward the recording where the mismatch lies without explaining it: it is WITHDRAWN
//     (the nearest candidate is never taken for an explanation), the model without it is
//     simulated again and the mismatch located against it; repeated until no accepted effect
//     acts on an unexplained region. Diagnosis::unexplained then holds where the mismatch is, its
//     sign and size, and the report says in plain words that it is located but unexplained,
//     with every candidate tried and why it failed.
// Chi-square: sum over force samples of ((fx_rec - fx_sim)/sigma_f)^2 plus over profile points
// of ((z_rec - z_sim)/sigma_p)^2, sigma_f and sigma_p the base residual's noise estimates
// (force_residual_noise, profile_residual_noise), kept fixed through the loop.
#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "diagnosis/recording.hpp"
#include "diagnosis/residuals.hpp"
#include "diagnosis/systematic.hpp"

namespace diagnosis {

// One effect switched on with its parameter values (SI units, names as the effect declares them).
struct EffectSetting {
  std::string name;
  std::map<std::string, double> params;
};

// What a simulation gives the diagnosis.
struct SimResult {
  ForceTrace force;                       // along travel (tool x, draft, vertical)
  std::vector<StationProfile> profiles;   // at (at least) the recording's stations
  // Draft attributed to the soil layers (N, mean over the data zone), names as the case has them;
  // may be empty.
  std::map<std::string, double> layer_draft;
};

using Simulator = std::function<SimResult(const std::vector<EffectSetting>&)>;

// A candidate as the diagnosis sees it: one magnitude parameter is fitted; the others are fixed
// (from the case, or set from the located mismatches by `place`).
struct CandidateSpec {
  std::string effect;                     // registry name
  std::string describe;                   // plain words, e.g. "a hard pan (stronger deep soil)"
  std::string magnitude;                  // the fitted parameter
  std::string unit;                       // of the magnitude
  double none = 0;                        // magnitude value that means "no effect"
  double probe = 0;                       // screening value
  double lower = 0, upper = 0;            // bounds of the magnitude
  std::map<std::string, double> fixed;    // other parameters
  // Optional: sets `fixed` parameters (and may change the probe, e.g. to the side the residual
  // lies on) from what was located (e.g. an along-track patch takes the travel range of the
  // strongest force region). Returns "" when placed, else why the candidate does not apply here
  // (it is then rejected with that reason).
  std::function<std::string(const struct Located&, std::map<std::string, double>&, double& probe)> place;
  // Non-empty when the recording itself points to this candidate, whatever the residual shows
  // (e.g. "the recorded speed averages 0.8 x the nominal one"): it is then screened and fitted
  // even in a round where no mismatch is located (the acceptance tests are the same).
  std::string evidence;
};

struct Located {
  LocateResult force;      // draft (fx) along travel
  LocateResult profile;    // station-averaged profile across the track
  std::map<std::string, double> layer_draft_sim;   // of the model it was located against
};

struct AcceptedEffect {
  EffectSetting setting;
  std::string describe, magnitude, unit;
  double value = 0, sd = 0;               // fitted magnitude and its standard uncertainty
  double p_fit = 1;                       // nested F test on the fit half
  double p_heldout = 1;                   // the held-out systematic residual's fall test (= heldout_fall.p_value)
  double chi2_before = 0, chi2_after = 0; // whole data
  SystematicFallTest heldout_fall;        // the held-out systematic residual, before -> after (step 5b)
};

struct RejectedEffect {
  std::string effect, why;
  double explained = 0;                   // screening share (0 when not screened)
};

struct FitSummary {
  double rms_fx = 0, rms_fz = 0;          // N (raw: reported, never the criterion)
  double rms_profile = 0;                 // m
  double chi2 = 0;
  std::size_t n_force = 0, n_profile = 0;
  // the systematic residual (diagnosis/systematic.hpp): draft (N) and station-averaged profile
  // (m) block means net of their noise, over all the data and over the held-out half
  SystematicResidual sys_fx, sys_profile, sys_fx_held, sys_profile_held;
  SystematicResidual sys_held;            // held-out draft and profile pooled (chi2, blocks, p_noise)
};

struct DiagnosisOptions {
  double alpha = 0.01;                    // acceptance level of both F tests
  double min_explained = 0.05;            // screening share below which a candidate is dropped
  int max_fit_evaluations = 5;            // simulations per fit
  int fit_top = 2;                        // screened candidates fitted per round (the best fit wins)
  int max_rounds = 4;
  int travel_blocks = 4;                  // split_fit_heldout
  double block_correlation_lengths = 4;   // systematic residual: block length in correlation lengths
  double act_z = 2;                       // step 6: an effect acts on a region when its change's mean there
                                          // is at least this many sd of that mean
  LocateOptions locate;
  // The base model on a bin of another seed (same case, same stations), or null. Given, the
  // force noise is estimated from the difference of the two realizations (estimate_noise_null,
  // force_noise_from_replicate) and the profile noise is at least the RMS of their profile
  // difference; else both come from the base residual itself (force_residual_noise, the
  // scatter between stations).
  const SimResult* replicate = nullptr;
  double replicate_seconds = 0;           // what the replicate cost (counted in Diagnosis::seconds)
  // ENSEMBLE mode, or null: the base model's K >= 2 realizations on K bins of different seeds,
  // the simulator then returning, for every setting, the mean over the same K bins
  // (mean_result). Given, the base model is their mean (not simulated again) and the noise comes
  // from their spread: one realization's draft sd s from the deviations of the K members from
  // their mean (pooled, K - 1 degrees of freedom per sample), its correlation from
  // estimate_noise_null of the first two members' difference, and the residual recording - mean
  // then carries s^2 (1 + 1/K) (the recording is one realization, the mean has s^2 / K) plus the
  // measurement noise (the recording's force_N, else the white excess of the residual over the
  // members' own); the profile point noise likewise. `replicate` is then not used.
  const std::vector<SimResult>* ensemble = nullptr;
  double ensemble_seconds = 0;            // what the K base runs cost
};

// The mean of several runs of the same case on different bins: force traces sample by sample (the
// tool's travel is prescribed, so the runs share their x; a trace of other x is interpolated onto
// the first's), profiles point by point over the runs with a value there (NaN where none has),
// the layer drafts. Throws std::invalid_argument for no runs or profiles at different stations.
SimResult mean_result(const std::vector<SimResult>& runs);

struct Diagnosis {
  Located located_base;                   // against the base model
  std::vector<AcceptedEffect> accepted;
  std::vector<RejectedEffect> rejected;
  FitSummary fit_before, fit_after;
  double sigma_force = 0, sigma_profile = 0;   // N, m (base residual noise)
  double rho_force = 0;                        // AR(1)-equivalent correlation the tests used
  bool noise_from_replicate = false;
  int ensemble = 1;                       // runs per simulation (K in ensemble mode, else 1)
  int simulations = 0;
  double seconds = 0;
  std::vector<std::string> log;           // one line per decision, for the report
  // step 6: the mismatch located against the final model, which no candidate explains (empty:
  // everything located was explained), and the effects withdrawn for it (also in `rejected`)
  Located unexplained;
  std::vector<std::string> withdrawn;
  std::size_t block_force = 0, block_profile = 0;   // points per block of the systematic residual
  SimResult base, final_model;            // for the pictures
};

Diagnosis diagnose(const Recording& rec, const Simulator& simulate, const std::vector<CandidateSpec>& candidates,
                   const DiagnosisOptions& options = {});

// diagnosis.json (mismatches, accepted_effects, rejected_effects, fit_before, fit_after, costs)
// and REPORT.md in plain words.
std::string diagnosis_json(const Recording& rec, const Diagnosis& d);
// One sentence: what was located, what explains it, what is located but unexplained.
std::string diagnosis_verdict(const Diagnosis& d);
std::string diagnosis_report_md(const Recording& rec, const Diagnosis& d);

}  // namespace diagnosis
