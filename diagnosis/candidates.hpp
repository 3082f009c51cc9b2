#pragma once
// The registered effects (diagnosis/effects.hpp) as candidates of the diagnosis loop
// (diagnosis/diagnose.hpp). Each effect states its own candidate spec in its file
// (EffectDef::candidate, a CandidateDef below): which parameter is the fitted magnitude, its
// "no effect" value, the screening probe, and how the recording, the case and the located
// mismatches place the other parameters; the bounds and unit are the magnitude parameter's own.
// default_candidates builds the specs from the registry; a registered effect without a
// CandidateDef (empty magnitude) is not a candidate (default_candidates lists it as skipped).
// Adding a candidate effect is its file (with its CandidateDef) and one registry row.
//
// What the registered effects state (their files hold the code):
//   effect              magnitude        none  probe                 placed / fixed
//   adhesion            surface_energy   0     5 J/m^2               -
//   hard_pan            strength_factor  1     3                     top/bottom: the deepest case layer the tool reaches
//                                                                    (or the depth band given), other factors 1
//   patch               strength_factor  1     2 (0.5 if the draft   x0/x1: the travel range of the strongest draft region
//                                              there is low)         (rejected when there is none, or it covers the whole
//                                                                    data zone: that is not a patch); depth: whole bin
//   stratification      contrast         1     0 (homogeneous)       -
//   rolling_resistance  factor           1     1.5                   -
//   recorded_speed      speed_factor     1     recorded mean speed   rejected when the recording has no speed column
//                                              / nominal in the zone
//   bond_spread         spread           0     0.5                   seed 1
#include <functional>
#include <string>
#include <vector>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/recording.hpp"

namespace diagnosis {

struct CandidateOptions {
  double tool_depth = 0.18;                    // m
  std::vector<double> layer_bottoms;           // m below the surface, top-down (the case's layers)
  std::vector<std::string> only;               // restrict to these effects (empty: all)
  bool bonds = true;                           // the base case forms bonds (else bond_spread, which acts
                                               // on bonds only, is rejected without a simulation)
};

// An effect's candidate spec as its file states it (EffectDef::candidate).
struct CandidateDef {
  std::string describe;                        // plain words for the report
  std::string magnitude;                       // the fitted parameter; empty: the effect is not a candidate
  double none = 0;                             // the magnitude's "no effect" value
  double probe = 0;                            // its screening value (clamped to the parameter's bounds)
  int rank = 0;                                // screening and report order of default_candidates (lower first,
                                               // registry order among equals)
  // Optional: what depends on the recording and the case (fixed parameters, a placement step,
  // evidence, another probe), set on the spec default_candidates built from the fields above.
  std::function<void(const Recording&, const CandidateOptions&, CandidateSpec&)> adapt;
};

std::vector<CandidateSpec> default_candidates(const Recording& rec, const CandidateOptions& opt,
                                              std::vector<std::string>* skipped = nullptr);

}  // namespace diagnosis
