#pragma once
// The registered effects (diagnosis/effects.hpp) as candidates of the diagnosis loop
// (diagnosis/diagnose.hpp): which parameter is the fitted magnitude, its "no effect" value, the
// screening probe and the bounds (the effect's own), and how the located mismatches place the
// others. One entry per registered effect; an effect the table does not know is not a candidate
// (default_candidates lists the names it skipped).
//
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

std::vector<CandidateSpec> default_candidates(const Recording& rec, const CandidateOptions& opt,
                                              std::vector<std::string>* skipped = nullptr);

}  // namespace diagnosis
