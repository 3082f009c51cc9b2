#pragma once
// The inverse solve of several fitted responses at once (issue #19 §2, a strength envelope as the
// target): the factor settings in a coded box whose predicted responses come closest to their
// targets in the weighted least-squares sense,
//
//   minimise  S(x) = sum_m w_m (y_m(x) - t_m)^2     over lower <= x <= upper,
//
// with w_m = 1 / t_m^2 by default (relative misses: a shear strength of 20 kPa at 25 kPa counts
// as much as one of 120 kPa at 200 kPa). With as many responses as factors and a reachable
// target, S = 0 at the solution; with more responses (four normal stresses, two or three
// factors) the minimum is the envelope's best approach, and S > 0 says by how much it misses.
//
// Every start (the box centre plus a Halton set) is relaxed by a bounded L-BFGS on S plus a tiny
// pull mu |x - anchor|^2 (which selects the point nearest the anchor where S has a flat valley);
// the lowest S wins (a tie within tie_tol relative going to the point nearest the anchor). A hit
// (S <= 1e-14, every response within about 1e-7 of its target) is then moved by SLSQP to the hit
// nearest the anchor, since hits usually form a continuum.
#include <Eigen/Core>

#include <vector>

#include "calibration/terms.hpp"

namespace calibration {

struct EnvelopeOptions {
  Eigen::VectorXd lower, upper;   // coded bounds; empty = -1 / +1 for every factor
  Eigen::VectorXd anchor;         // empty = box centre
  std::vector<double> weights;    // one per response; empty = 1 / t_m^2
  int n_starts = 64;              // Halton points besides the centre
  double regulariser = 1e-10;
  double tie_tol = 1e-9;          // relative, on S
  int max_eval = 4000;            // per local solve
};

struct EnvelopeSolution {
  Eigen::VectorXd x;                  // coded
  std::vector<double> predicted;      // y_m(x)
  std::vector<double> relative_miss;  // (y_m(x) - t_m) / t_m
  double objective = 0;               // S(x), without the pull
  double worst_relative_miss = 0;     // max_m |relative_miss|
  bool on_boundary = false;           // some x_j at a bound (the box may be too small)
};

/// Throws std::invalid_argument for no models, models with different factor counts, a target or
/// weight count other than the models', a non-finite or zero target (with default weights), or
/// inconsistent bounds.
EnvelopeSolution envelope_solve(const std::vector<PolynomialModel>& models, const std::vector<double>& targets,
                                const EnvelopeOptions& options = {});

}  // namespace calibration
