#pragma once
// Designs of experiments in coded units (rows = runs, columns = factors).
#include <Eigen/Core>

#include <optional>
#include <vector>

namespace calibration {

// Plackett–Burman two-level screening design with N = 12, 20 or 24 runs and N-1 columns.
// Row i (0-based, i < N-1) is the generator row shifted cyclically right by i (so column j of
// row i is generator[(j - i) mod (N-1)]); the last row is all -1. For N = 12 the generator is
// + + - + + + - - - + - (Plackett & Burman 1946). Throws std::invalid_argument for other N.
Eigen::MatrixXd plackett_burman(int runs);

// Two-level full factorial 2^k in standard (Yates) order: factor 0 alternates fastest, the
// first run is all -1. 1 <= k <= 20.
Eigen::MatrixXd full_factorial(int k);

// alpha of a rotatable central composite design with a full 2^k factorial part: (2^k)^(1/4).
double rotatable_alpha(int k);

// Central composite design: 2^k factorial runs (standard order), then 2k axial runs
// (-alpha, +alpha for factor 0, then factor 1, ...), then n_centre centre runs. alpha defaults
// to rotatable_alpha(k).
Eigen::MatrixXd central_composite(int k, int n_centre, std::optional<double> alpha = {});

// Box–Behnken design for k >= 3 factors: for every pair of factors (i < j, lexicographic) the
// 2^2 factorial at +-1 with the other factors at 0, then n_centre centre runs. For k = 3, 4, 5
// this is Box & Behnken's (1960) design (12, 24, 40 edge runs); for k >= 6 the published designs
// use larger incomplete blocks, and this pairwise variant (2k(k-1) runs) is returned instead.
Eigen::MatrixXd box_behnken(int k, int n_centre);

// Path of steepest ascent (or descent) from a first-order model in coded units:
// point s = origin + s * delta, s = 0..n_steps, where delta is parallel to `gradient` and the
// lead factor moves by lead_step (coded units, sign taken from the gradient direction).
// Throws std::invalid_argument if the lead factor's gradient component is zero.
Eigen::MatrixXd steepest_ascent_path(const Eigen::VectorXd& gradient, const Eigen::VectorXd& origin,
                                     int lead_factor, double lead_step, int n_steps,
                                     bool ascent = true);

}  // namespace calibration
