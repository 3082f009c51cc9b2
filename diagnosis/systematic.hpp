#pragma once
// The SYSTEMATIC residual (issue #21): the part of a residual that its noise does not explain.
// One realization of a DEM trench carries its own scatter (about a third of the draft in the
// small case), a floor no model removes: the raw RMS of recording - model cannot fall below it,
// so "the fit improves" is judged on block means instead, where the noise averages out and what
// remains is systematic.
//
// BLOCKS. A residual series (the draft along travel; the station-averaged surface profile across
// the track) with noise of per-point sd s_k and AR(1) correlation rho along the series
// (diagnosis/residuals.hpp, NOISE MODEL) is cut into blocks of m consecutive points, m the
// smallest whole number >= c tau, tau = (1 + rho)/(1 - rho) the integrated correlation time in
// points (the number of points worth one independent one) and c = correlation_lengths (default
// 4). Blocks never cross a change of `group` (the travel blocks of the fit / held-out split, the
// stations of a half when their grids differ); a run of n points in one group gives max(1,
// floor(n / m)) blocks of near-equal length. Each block mean b_j has the noise variance
// v_j = (1/m_j^2) sum_{a, b in j} s_a s_b rho^|a - b| and neighbouring blocks the covariance of
// the same sum over their pairs: C, the blocks' noise covariance, exact under the AR(1) model;
// with m >= 4 tau its off-diagonal part is small, and the block means depend on the noise mainly
// through its long-run variance, which is what the noise estimates get right even where the
// noise is not AR(1)-shaped (a DEM draft's oscillating autocorrelation).
//
// SYSTEMATIC RESIDUAL of one series: S = sqrt(max(0, mean_j (b_j^2 - v_j))), the RMS of the
// block means net of their expected noise (unit of the series); and X = b' C^-1 b, chi-square
// with J degrees of freedom when the residual is noise alone (p_noise = P(chi2_J >= X)).
//
// FALL TEST (systematic_fall_test): base and fitted model on the same blocks (held-out half,
// draft and profile together: their noises are independent, C block-diagonal). With L the
// Cholesky factor of C (C = L L'), w = L^-1 b (white under the noise), d = w_base - w_model (the
// fitted change, whitened) the fall of the systematic chi-square is
//   Delta = |w_base|^2 - |w_model|^2 = 2 w_base.d - |d|^2.
// Under the null "the effect explains nothing of the held-out residual" (w_base ~ N(0, I) about
// its systematic part orthogonal to d, and d fixed by the fit half it never saw),
// P(Delta' >= Delta) = P(Z >= w_base.d / |d|): z = w_base.d / |d| is standard normal, the
// one-sided p = 1 - Phi(z) is exact, and the fall is significant at alpha when p < alpha (and
// Delta > 0, which needs z > |d| / 2).
#include <cstddef>
#include <vector>

namespace diagnosis {

// A residual series with its noise: per-point sd, one AR(1) correlation along the series.
struct BlockSeries {
  std::vector<double> residual;    // per point (finite)
  std::vector<double> sd;          // noise sd per point (> 0)
  std::vector<int> group;          // blocks never cross a change of group (empty: one group)
  std::vector<double> pos;         // position of each point (m), for the blocks' ranges (may be empty)
  double rho = 0;                  // lag-one correlation along the series, in [0, 1)
};

// Points per block: ceil(c (1 + rho)/(1 - rho)), at least 1.
std::size_t block_length(double rho, double correlation_lengths = 4);

struct Blocks {
  std::vector<std::size_t> first, last;   // inclusive point ranges
  std::vector<double> from, to;           // positions (NaN without pos)
  std::vector<double> mean;               // block means of the residual
  std::vector<double> cov;                // J x J noise covariance, row-major
  std::size_t size() const { return mean.size(); }
  double var(std::size_t j) const { return cov[j * size() + j]; }
};
// Throws std::invalid_argument on size mismatch, a non-finite value or sd <= 0.
Blocks make_blocks(const BlockSeries& s, std::size_t points_per_block);
// The same blocks (ranges, covariance) over another residual of the same points.
Blocks same_blocks(const Blocks& b, const std::vector<double>& residual);

struct SystematicResidual {
  double rms = 0;          // S (above), the series' unit; 0 with no blocks
  double raw_rms = 0;      // sqrt(mean_j b_j^2)
  double noise_rms = 0;    // sqrt(mean_j v_j)
  double chi2 = 0;         // b' C^-1 b
  int blocks = 0;
  double p_noise = 1;      // P(chi2_blocks >= chi2): the block means are noise alone
};
SystematicResidual systematic_residual(const Blocks& b);
// Several independent series (draft and profile) pooled: S over all blocks of all series in
// their own unit is not meaningful, so only chi2, blocks and p_noise are pooled (rms fields 0).
SystematicResidual pooled_systematic(const std::vector<const Blocks*>& parts);

struct SystematicFallTest {
  double chi2_base = 0, chi2_model = 0;   // b' C^-1 b of each
  double fall = 0;                        // chi2_base - chi2_model
  double z = 0;                           // w_base.d / |d|
  double p_value = 1;                     // one-sided, 1 - Phi(z); 1 when d = 0 or no blocks
  int blocks = 0;
};
// base[i] and model[i]: the same blocks (same_blocks) of series i under the two models.
SystematicFallTest systematic_fall_test(const std::vector<const Blocks*>& base, const std::vector<const Blocks*>& model);

}  // namespace diagnosis
