#pragma once
// The diagnosis of a SCALAR recording (diagnosis/recording.hpp: a field paper's mean draft, trench
// width and ridge height, perhaps its lab values) — issue #7's "run it on the paper's field
// numbers too, and report what it can and cannot conclude from so little data". The full
// diagnosis (diagnosis/diagnose.hpp) needs a trace to locate along and to split into fit and
// held-out halves; a handful of numbers has neither, so this says less, and says so:
//
//  1. BASE and REPLICATES. The base model, and the base model on R >= 1 bins of other seeds:
//     K = R + 1 realizations of the model.
//     K = 2 (one replicate): the model's value is the base run's; each quantity's noise is that
//     one run's scatter — the larger of its within-run standard error (draft: the AR(1) variance
//     of the data-zone mean, diagnosis/residuals.hpp; width and ridge: the sd over the valid
//     stations / sqrt(n)) and |base - replicate| / sqrt(2).
//     K >= 3: the model's value is the mean of the K realizations and its noise the standard
//     error of that mean, s / sqrt(K), s the sample sd between the realizations (each
//     realization's within-run scatter is part of s, so it is not added again). A quantity that
//     only some realizations produce is not produced (as the validation counts it).
//     In both, the recording's sd is added in quadrature when given. Without it the noise is the
//     model's only: a lower bound, so significance is optimistic (said in the report).
//  2. MISMATCH. r = recorded - model, z = r / noise, significant when |z| exceeds the two-sided
//     quantile at alpha / (number of quantities) (Bonferroni): of the normal for K = 2, of
//     Student's t for K >= 3 with the Welch-Satterthwaite degrees of freedom
//     nu = (K - 1) (a + b)^2 / a^2, a = s^2 / K, b = the recording's variance (taken as known),
//     so that an sd from a few realizations is not trusted more than it deserves. A quantity the
//     model does not produce (no trench opened, so no width or ridge) is a mismatch of kind.
//  3. SCREEN. Each candidate once at its probe, on the base run's bin. Its change
//     d_k = probe_k - base_k per quantity (the same bin, but not a pairing that removes the noise:
//     a different trajectory scatters as much as a different bin) is added to the model's value
//     for a prediction. On the PRIMARY quantity (the draft when given and measured, else the measured one with the
//     largest |z|) the linear scale a = r / d places the magnitude p = none + a (probe - none) at
//     which it would match. Ruled out: a candidate whose place() refuses (a patch needs a located
//     travel range, a scalar recording has none; the recorded speed needs a speed column), whose
//     change is within the noise of a difference of two runs (|d| below sqrt 2 x one run's
//     scatter: K = 2 the noise above, K >= 3 the sd s between realizations; the same bin does not
//     pair the trajectory's scatter away), or whose p lies outside
//     its bounds (for a one-sided effect, e.g. adhesion >= 0, that is where one that moves the
//     primary quantity away ends up). Else consistent (p beyond the probe or on the other side of
//     "none" is marked extrapolated: the check below tests it); the other
//     quantities' predicted change at p (linear) is reported, and whether each moves toward the
//     recording.
//  4. CHECK. The consistent candidates, best first (smallest standardised misfit over the measured
//     quantities predicted at p), at most check_top, are simulated once at p on the base run's
//     bin: measured misfit of the model's value plus that change.
//  5. NO ACCEPTANCE. A candidate with one free magnitude can always match one number; with n
//     numbers and nothing held out, the full diagnosis's rule (an improvement that holds on data
//     the fit never saw) cannot be applied. The result names consistent and ruled-out candidates
//     and what data would decide between them, never an accepted effect.
#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/recording.hpp"

namespace diagnosis {

// A simulated quantity: its value (NaN when the run does not produce it: no trench) and its
// within-run standard error (NaN when unknown), from n samples or stations.
struct ScalarValue {
  double value = 0;
  double se = 0;
  int n = 0;
};
struct ScalarSim {
  std::map<std::string, ScalarValue> q;   // by scalar_keys()
};
using ScalarSimulator = std::function<ScalarSim(const std::vector<EffectSetting>&)>;

struct ScalarMismatch {
  std::string key;
  double recorded = 0;
  double simulated = 0;        // the model's value (K = 2: the base run; K >= 3: the mean); NaN when not produced
  double replicate = 0;        // the first replicate's value (NaN when not produced)
  double base_run = 0;         // the base run's value (the probes' changes are taken from it)
  std::vector<double> realizations;                    // every realization's value, base first (NaN: not produced)
  int produced_in = 0;                                 // realizations that produce it
  double residual = 0, relative = 0;                   // recorded - simulated; / recorded
  double noise = 0, z = 0;                             // noise: see the top
  double noise_within = 0;                             // the base run's within-run standard error
  double noise_replicate = 0;                          // K = 2: |base - replicate| / sqrt 2; K >= 3: s / sqrt K
  double sd_between = 0;                               // K >= 3: s, the sd between realizations (else NaN)
  double noise_one_run = 0;                            // one run's scatter (K = 2: noise; K >= 3: s); probes are judged by it
  double dof = 0;                                      // of the z test (infinity: normal)
  double z_critical = 0;                               // this quantity's threshold
  bool measured = false;                               // the model produces it (in every realization)
  int n = 0;                                           // samples (draft) or valid stations of the base run
  bool significant = false;
};

struct ScalarCandidate {
  std::string effect, describe, magnitude, unit;
  double none = 0, probe = 0, lower = 0, upper = 0;
  std::map<std::string, double> fixed;
  bool screened = false;
  std::map<std::string, double> at_probe;     // simulated at the probe (NaN: not produced)
  double scale = 0;                           // a on the primary quantity
  double needed = 0;                          // p, the magnitude that would match it (linear)
  bool extrapolated = false;                  // p beyond the probe or on the other side of none
  std::map<std::string, double> predicted;    // each quantity at p (linear), NaN where unknown
  bool consistent = false;
  std::string why;                            // why ruled out ("" when consistent)
  double predicted_misfit = 0;                // sum of z^2 over the measured quantities at p (linear)
  bool checked = false;
  std::map<std::string, double> at_needed;    // simulated at p
  double checked_misfit = 0;                  // sum of z^2 over the quantities measured there
};

struct ScalarDiagnosisOptions {
  double alpha = 0.05;
  int check_top = 2;
};

struct ScalarDiagnosis {
  std::vector<ScalarMismatch> mismatches;     // one per recorded quantity
  std::string primary;                        // the quantity the screen scales on ("" when none)
  std::vector<ScalarCandidate> candidates;
  double base_misfit = 0;                     // sum of z^2 over the measured quantities
  double z_critical = 0;                      // the normal quantile (each quantity's own: ScalarMismatch::z_critical)
  int realizations = 2;                       // K: the base run and its replicates
  bool recording_sd_given = false;
  int simulations = 0;
  double seconds = 0;
  std::vector<std::string> log;
  std::vector<std::string> conclusions;       // plain sentences for the report
};

// `simulate({})` is the base model; `replicates` the base model on bins of other seeds (at least
// one). Throws std::invalid_argument for an empty recording, no replicate, or a simulation without
// a recorded key.
ScalarDiagnosis diagnose_scalars(const ScalarRecording& rec, const ScalarSimulator& simulate,
                                 const std::vector<ScalarSim>& replicates, const std::vector<CandidateSpec>& candidates,
                                 const ScalarDiagnosisOptions& options = {});
// One replicate (K = 2).
ScalarDiagnosis diagnose_scalars(const ScalarRecording& rec, const ScalarSimulator& simulate, const ScalarSim& replicate,
                                 const std::vector<CandidateSpec>& candidates, const ScalarDiagnosisOptions& options = {});

std::string scalar_diagnosis_json(const ScalarRecording& rec, const ScalarDiagnosis& d);
std::string scalar_diagnosis_report_md(const ScalarRecording& rec, const ScalarDiagnosis& d);

}  // namespace diagnosis
