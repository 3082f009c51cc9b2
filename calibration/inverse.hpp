#pragma once
// Inverse solve of a fitted response surface: factor settings in a coded box whose predicted
// response equals a target.
//
// Every start point (the box centre plus a Halton low-discrepancy set) is first relaxed by a
// bounded L-BFGS on (y(x) - target)^2 + mu |x - anchor|^2 with a tiny mu, then polished by SLSQP
// on |x - anchor|^2 subject to y(x) = target (the mu -> 0 limit of the same penalty problem):
// each solution is a local minimiser of the distance to the anchor on the target level set, so it
// is well defined even though the level set is a continuum. Solutions closer than dedup_tol
// (max-norm, coded units) are merged; they are returned sorted by distance to the anchor.
#include "calibration/terms.hpp"

#include <Eigen/Core>

#include <vector>

namespace calibration {

struct InverseOptions {
  Eigen::VectorXd lower;   // coded bounds; empty = -1 for every factor
  Eigen::VectorXd upper;   // empty = +1
  Eigen::VectorXd anchor;  // point the regulariser pulls to; empty = box centre
  int n_starts = 64;       // Halton points besides the centre
  double regulariser = 1e-8;
  double hit_tol = 1e-10;  // |y(x) - target| for a hit
  double dedup_tol = 1e-4;
  int max_eval = 2000;     // per local solve
};

struct InverseSolution {
  Eigen::VectorXd x;       // coded
  double predicted = 0.0;
  double residual = 0.0;   // predicted - target
  double distance = 0.0;   // |x - anchor|
};

struct InverseResult {
  std::vector<InverseSolution> solutions;  // empty if the target is not reachable in the box
  InverseSolution closest;                 // the best approach found (a hit if any exist)
  bool reachable() const { return !solutions.empty(); }
};

InverseResult inverse_solve(const PolynomialModel& model, double target,
                            const InverseOptions& options = {});

// The start points of the multistart solves (inverse_solve, envelope_solve): the centre of the box
// [lo, hi], then n_halton points of the Halton sequence scaled into it; one row each.
Eigen::MatrixXd start_points(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int n_halton);

// The first n points of the Halton sequence in [0,1)^dim (bases = the first dim primes),
// skipping the origin. dim <= 32.
Eigen::MatrixXd halton_points(int n, int dim);

}  // namespace calibration
