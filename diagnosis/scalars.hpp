#pragma once
// The diagnosis of a SCALAR recording (diagnosis/recording.hpp: a field paper's mean draft, trench
// width and ridge height, perhaps its lab values) — issue #7's "run it on the paper's field
// numbers too, and report what it can and cannot conclude from so little data". The full
// diagnosis (diagnosis/diagnose.hpp) needs a trace to locate along and to split into fit and
// held-out halves; a handful of numbers has neither, so this says less, and says so:
//
//  1. BASE and REPLICATE. The base model, and the base model on a bin of another seed. Each
//     quantity's noise is the model's own scatter — the larger of its within-run standard error
//     (draft: the AR(1) variance of the data-zone mean, diagnosis/residuals.hpp; width and ridge:
//     the sd over the valid stations / sqrt(n)) and |base - replicate| / sqrt(2) — plus the
//     recording's sd in quadrature when given. Without it the noise is the model's only: a lower
//     bound, so significance is optimistic (said in the report).
//  2. MISMATCH. r = recorded - base, z = r / noise, significant when |z| exceeds the two-sided
//     normal quantile at alpha / (number of quantities) (Bonferroni). A quantity the model does not
//     produce (no trench opened, so no width or ridge) is a mismatch of kind, named as such.
//  3. SCREEN. Each candidate once at its probe. Its change d_k = probe_k - base_k per quantity.
//     On the PRIMARY quantity (the draft when given and measured, else the measured one with the
//     largest |z|) the linear scale a = r / d places the magnitude p = none + a (probe - none) at
//     which it would match. Ruled out: a candidate whose place() refuses (a patch needs a located
//     travel range, a scalar recording has none; the recorded speed needs a speed column), whose
//     change is within the noise (|d| < noise: the data cannot see it), or whose p lies outside
//     its bounds (for a one-sided effect, e.g. adhesion >= 0, that is where one that moves the
//     primary quantity away ends up). Else consistent (p beyond the probe or on the other side of
//     "none" is marked extrapolated: the check below tests it); the other
//     quantities' predicted change at p (linear) is reported, and whether each moves toward the
//     recording.
//  4. CHECK. The consistent candidates, best first (smallest standardised misfit over the measured
//     quantities predicted at p), at most check_top, are simulated once at p: measured misfit.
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
  double recorded = 0, simulated = 0, replicate = 0;   // simulated/replicate NaN when not produced
  double residual = 0, relative = 0;                   // recorded - simulated; / recorded
  double noise = 0, z = 0;                             // noise: see the top
  double noise_within = 0, noise_replicate = 0;        // its parts
  bool measured = false;                               // the base model produces it
  int n = 0;                                           // samples (draft) or valid stations it is from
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
  double z_critical = 0;
  bool recording_sd_given = false;
  int simulations = 0;
  double seconds = 0;
  std::vector<std::string> log;
  std::vector<std::string> conclusions;       // plain sentences for the report
};

// `simulate({})` is the base model; `replicate` the base model on a bin of another seed.
// Throws std::invalid_argument for an empty recording or a simulation without a recorded key.
ScalarDiagnosis diagnose_scalars(const ScalarRecording& rec, const ScalarSimulator& simulate, const ScalarSim& replicate,
                                 const std::vector<CandidateSpec>& candidates, const ScalarDiagnosisOptions& options = {});

std::string scalar_diagnosis_json(const ScalarRecording& rec, const ScalarDiagnosis& d);
std::string scalar_diagnosis_report_md(const ScalarRecording& rec, const ScalarDiagnosis& d);

}  // namespace diagnosis
