#pragma once
// Residuals of a simulated run against a recording (issue #7, "Locate"): alignment of the
// simulated force trace and profiles onto the recording's samples, a robust noise estimate from
// the data, the significant regions of the residual along travel (force) and across the track
// (profiles), RMS fit statistics, the nested-model F test and the fit / held-out split.
// Pure data and statistics: nothing here runs a simulation.
//
// NOISE MODEL. The residual r_i = recorded - simulated at consecutive samples is modelled as a
// smooth (or piecewise constant) systematic part plus stationary Gaussian AR(1) noise,
// e_i = rho e_{i-1} + sqrt(1 - rho^2) sigma eta_i, eta_i ~ N(0, 1): marginal sd sigma, lag-k
// autocorrelation rho^k (Box & Jenkins, Time Series Analysis, ch. 3). A DEM tool's force is
// strongly autocorrelated at kHz sampling (force chains build up over several samples), so
// white-noise formulas would understate the variance of a mean by the factor (1 + rho)/(1 - rho).
//
// NOISE ESTIMATE (estimate_noise). Robust, from the series itself, insensitive to a smooth signal
// and to a few steps: for lags k = 1..K the second differences d_i = r_{i+k} - 2 r_i + r_{i-k}
// cancel any locally linear signal; under the AR(1) model
//   Var d = sigma^2 (6 - 8 rho^k + 2 rho^{2k}) = 2 sigma^2 (1 - rho^k)(3 - rho^k),
// estimated robustly by W_k = (1.4826 MAD(d))^2 (MAD about the median, 1.4826 = 1/Phi^-1(3/4),
// Hampel 1974; Rousseeuw & Croux 1993). sigma and rho are the least-squares fit of
// log W_k = log sigma^2 + log(2 (1 - rho^k)(3 - rho^k)) over k (rho on a grid in [0, 0.98];
// anti-correlated noise is taken as white, which is conservative for means). For white noise
// this is the classical difference-based estimate (von Neumann 1941; the first-difference form
// MAD(r_{i+1} - r_i) / (0.6745 sqrt 2) is white_noise_sd below).
//
// LOCATING (locate_regions). Two steps, family-wise false-region rate alpha, split in halves:
//  1. Binary segmentation of the mean (Vostrikova 1981; Scott & Knott 1974): in a segment of
//     length L the CUSUM statistic T_k = |S_k - (k/L) S_L| / sd(S_k - (k/L) S_L), k in
//     [min_segment, L - min_segment], with the EXACT standard deviation under the AR(1) model
//     (so T_k ~ N(0, 1) for every k); split at the maximum when it exceeds lambda, recurse.
//     lambda is the (1 - alpha/2) quantile of max_k T_k over the whole zone under the null,
//     from a parametric bootstrap (null_draws AR(1) series with the estimated rho, fixed seed:
//     deterministic). Using the whole-zone lambda on shorter segments is conservative. Then
//     each change point is re-placed at the best single split between its two neighbours (two
//     sweeps), which undoes the pull of a second change on the first split of a segment.
//  2. Each segment's mean residual is tested against zero: z = mean / sqrt(Var mean), Var mean
//     exact under AR(1) (variance_of_mean), two-sided p, Bonferroni over the segments
//     (p_adjusted = min(1, K p)), significant when p_adjusted < alpha/2.
//  Under pure noise a false region needs a false split (probability <= alpha/2) or a
//  significant mean among the segments (<= alpha/2 given the segmentation), so the rate is
//  <= alpha when rho is known. An estimated rho that comes out low would understate the variance
//  of every mean, so both steps use the upper 95 % bound rho + 1.645 rho_se
//  (NoiseEstimate::rho_upper, rho_se from a parametric bootstrap of the estimator).
//  Measured with the defaults (tests/diagnosis/test_residuals.cpp, DIAG_PRINT=1 prints them):
//  pure noise, n = 600: false-region rate 1 % (white, 200 seeds), 4 % (AR(1) rho = 0.6,
//  100 seeds); a hidden +15 % step over 150 of 600 samples, noise sd 5 % of the force:
//  found with both ends within 2 sample spacings in 93 % of 60 seeds (white and AR(1)
//  rho = 0.6 alike), magnitude 14.95 % on average, other (spurious) regions in 8 % (white) and
//  7 % (AR(1)) of the seeds. Noise: sigma within 15 % in 200 of 200 white series (n = 500).
//  Limits: at rho = 0.9 (n = 600) the AR(1) fit is poorly identified and the false-region rate
//  rises to about 10 %; noise that is not AR(1)-like (long memory, heavy tails) is not covered.
//
// F TEST (nested_f_test): F = ((RSS_base - RSS_ext)/(p_ext - p_base)) / (RSS_ext/(n_eff - p_ext))
// with F(p_ext - p_base, n_eff - p_ext) (e.g. Draper & Smith, Applied Regression Analysis,
// §6.2). With autocorrelated residuals the reduction of RSS by a smooth effect carries the
// long-run variance sigma^2 (1 + rho)/(1 - rho) per degree of freedom while RSS_ext / n carries
// sigma^2, so n_eff = n (1 - rho)/(1 + rho) in place of n keeps the test calibrated.
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "diagnosis/recording.hpp"

namespace diagnosis {

// ---------------------------------------------------------------------------------- alignment

// A simulated force trace along travel (e.g. coupling::TrenchRun's force samples: tool_x,
// draft, vertical force). x non-decreasing; samples at equal x are averaged.
struct ForceTrace {
  std::vector<double> x;     // m
  std::vector<double> fx;    // N, draft
  std::vector<double> fz;    // N, vertical, up
};

// The recording's force samples in the data zone (x0 <= x <= x1) and the simulated trace
// linearly interpolated at their x. Because travel is non-decreasing these samples are the
// contiguous recording rows first_index .. first_index + size() - 1.
struct AlignedForce {
  std::size_t first_index = 0;
  std::vector<double> x;                      // m
  std::vector<double> fx_rec, fz_rec;         // N
  std::vector<double> fx_sim, fz_sim;         // N
  std::size_t size() const { return x.size(); }
};

// Linear interpolation of (xs, ys), xs increasing, over the points whose y is finite. Outside
// their range: NaN (Ends::nan) or the end value (Ends::clamp).
class LinearInterp {
 public:
  enum class Ends { nan, clamp };
  LinearInterp(std::span<const double> xs, std::span<const double> ys, Ends ends = Ends::nan);
  double operator()(double q) const;

 private:
  std::vector<double> x_, y_;
  Ends ends_;
};

// Throws std::invalid_argument when the trace is malformed (sizes, non-finite, decreasing x) or
// does not cover the recording's data-zone samples (no extrapolation).
AlignedForce align_force(const Recording& rec, const ForceTrace& sim);

// One station: the recording's y and z, and the simulated profile interpolated there. The
// simulated z may hold NaN (an empty bin, coupling::Profile); interpolation runs between the
// finite neighbours, and z_sim is NaN outside the simulated profile's finite range.
struct AlignedProfile {
  double station_x = 0;                       // m
  std::vector<double> y, z_rec, z_sim;        // m
};

// One AlignedProfile per recording station, in station order. `sim` must hold a profile at
// every recorded station (|x difference| <= station_tolerance) with y strictly increasing;
// otherwise std::invalid_argument.
std::vector<AlignedProfile> align_profiles(const Recording& rec,
                                           const std::vector<StationProfile>& sim,
                                           double station_tolerance = limits::kStationTolerance);

// The station-averaged profile residual on the first station's y: every station's residual
// z_rec - z_sim is linearly interpolated onto that grid (within its own range, NaN skipped) and
// averaged over the stations present; grid points with no station are dropped.
struct MeanProfileResidual {
  std::vector<double> y;                      // m
  std::vector<double> residual;               // m, mean of z_rec - z_sim over the stations
  std::vector<double> z_rec, z_sim;           // m, station means
  std::vector<int> stations;                  // stations averaged at each y
};
MeanProfileResidual mean_profile_residual(const std::vector<AlignedProfile>& profiles);

// ---------------------------------------------------------------------------------- noise

struct NoiseEstimate {
  double sigma = 0;          // marginal sd of one sample, in the series' unit
  double rho = 0;            // lag-1 autocorrelation of the AR(1) model, in [0, 0.98]
  std::size_t n = 0;         // samples it was estimated from (0 when given)
  double rho_se = 0;         // bootstrap sd of the rho estimate (0: rho taken as exact)
  // sd of the mean of many samples times sqrt(m): sigma sqrt((1 + rho)/(1 - rho)).
  double long_run_sigma() const;
  // min(0.98, rho + 1.645 rho_se): the one-sided 95 % upper bound the tests use.
  double rho_upper() const;
};

// MAD of the first differences / (0.6745 sqrt 2): the sd of white noise on a smooth signal.
double white_noise_sd(std::span<const double> series);

// The AR(1) estimate described at the top (lags 1..K, K = min(max_lag, max(2, n/50))),
// with rho_se from a parametric bootstrap of the estimator (40 AR(1) series of the same length
// with the estimated sigma and rho, fixed seed). Needs at least 8 values (std::invalid_argument
// otherwise).
NoiseEstimate estimate_noise(std::span<const double> series, int max_lag = 8);

// Var of the mean of m consecutive samples under the AR(1) model:
// sigma^2/m^2 (m + 2 sum_{k=1}^{m-1} (m - k) rho^k).
double variance_of_mean(const NoiseEstimate& noise, std::size_t m);
// m samples worth this many independent ones for a mean: sigma^2 / Var(mean).
double effective_sample_size(std::size_t m, double rho);

// ---------------------------------------------------------------------------------- locating

struct LocateOptions {
  double alpha = 0.05;             // family-wise false-region rate (half per step, see top)
  std::size_t min_segment = 6;     // shortest segment of the segmentation, samples (>= 1)
  int null_draws = 400;            // parametric-bootstrap series for the CUSUM threshold
  std::uint64_t seed = 20261;      // of the bootstrap (the result is deterministic)
};

// A segment of the residual: samples first..last (inclusive), positions from..to (m: travel x
// for force, y for profiles).
struct Region {
  std::size_t first = 0, last = 0;
  double from = 0, to = 0;         // m
  double mean_residual = 0;        // N (force) or m (profile)
  double reference_mean = 0;       // simulated mean over the region (NaN without a reference)
  double relative = 0;             // mean_residual / reference_mean (NaN without a reference)
  double z = 0;                    // mean / sd(mean)
  double p_value = 1;              // two-sided, this segment alone
  double p_adjusted = 1;           // Bonferroni over the segments
  double n_eff = 0;                // effective samples of the mean
  bool significant = false;
  // Profiles only (NaN for force): the range of the recorded (station-averaged) surface height
  // over the band, m (z up, z = 0 the original surface; -z is the depth below it).
  double z_min = 0, z_max = 0;
  double mean_residual_mm() const { return 1e3 * mean_residual; }
  double relative_percent() const { return 1e2 * relative; }
};

struct LocateResult {
  std::vector<Region> regions;     // the significant segments in order of position, runs of
                                   // adjacent ones with the same sign merged into one region
  std::vector<Region> segments;    // every segment of the segmentation
  NoiseEstimate noise;             // as given
  double rho_used = 0;             // noise.rho_upper(): the correlation the tests used
  double cusum_threshold = 0;      // lambda
  double z_threshold = 0;          // |z| above which a segment is significant
};

// pos: positions (increasing), residual: r at pos, reference: the simulated values at pos (for
// reference_mean and relative; may be empty), band: recorded z at pos for Region::z_min/z_max
// (may be empty). Throws std::invalid_argument on size mismatch, fewer than 8 samples or
// noise.sigma <= 0.
LocateResult locate_regions(std::span<const double> pos, std::span<const double> residual,
                            std::span<const double> reference, std::span<const double> band,
                            const NoiseEstimate& noise, const LocateOptions& options = {});

enum class ForceComponent { fx, fz };

// The noise of the force residual: sigma and rho estimated from the residual itself (so the
// simulation's own scatter is included). When the recording gives noise force_N it is a lower
// bound (the residual also carries the simulation's scatter): sigma = max(force_N, estimate);
// rho is always estimated from the residual.
NoiseEstimate force_residual_noise(const Recording& rec, const AlignedForce& a, ForceComponent c);

// The noise of a series known to hold no signal: the difference of two realizations of the same
// model (the base case on two bins of different seeds), sampled like the recording. Under "no
// effect" the residual recording - model is such a difference plus measurement noise, so this is
// the null the tests need, and it is estimated without the signal that the residual itself
// carries. sigma = RMS about zero (a mean offset between realizations is part of what two soils
// differ by). The correlation: the integrated autocorrelation time tau = 1 + 2 sum_k rho_k, summed
// by Geyer's initial positive (monotone) sequence (Geyer 1992, Statistical Science 7), turned into
// the AR(1) coefficient with the same tau, rho = (tau - 1)/(tau + 1), so the variance of a long
// mean is right even when the autocorrelation is not AR(1)-shaped (a DEM draft oscillates with the
// soil wedge's failure cycle: its autocorrelation has negative lobes, which the initial sequence
// stops before, so tau errs on the long side). rho_se from a parametric bootstrap of this
// estimator (40 AR(1) series, fixed seed). Needs at least 8 values (std::invalid_argument).
NoiseEstimate estimate_noise_null(std::span<const double> null_series);

// The force residual noise with a replicate of the base model (`replicate`: the base model on a
// bin of another seed, aligned to the same recording samples as `base`): estimate_noise_null of
// replicate - base, and the measurement noise added in quadrature: the recording's force_N when
// given, else the white excess of the residual over the null,
// max(0, white_noise_sd(rec - base)^2 - white_noise_sd(replicate - base)^2). Throws
// std::invalid_argument when the two alignments differ in samples.
NoiseEstimate force_noise_from_replicate(const Recording& rec, const AlignedForce& base, const AlignedForce& replicate,
                                         ForceComponent c);
// The same for the station-averaged profile residual; with profile_m given the lower bound is
// profile_m / sqrt(mean number of stations averaged).
NoiseEstimate profile_residual_noise(const Recording& rec, const MeanProfileResidual& m);

// Significant travel ranges of recorded - simulated force (relative to the simulated mean),
// against `noise` when it is known (e.g. force_noise_from_replicate), else against
// force_residual_noise of the residual itself.
LocateResult locate_force_regions(const Recording& rec, const AlignedForce& a, ForceComponent c,
                                  const LocateOptions& options = {}, const NoiseEstimate* noise = nullptr);
// Significant lateral bands of the station-averaged profile residual, with their depth band.
LocateResult locate_profile_bands(const Recording& rec, const MeanProfileResidual& m,
                                  const LocateOptions& options = {});

// ---------------------------------------------------------------------------------- fit

// sqrt(mean of v^2) over the finite entries (NaN when there are none).
double rms(std::span<const double> v);

struct FitStatistics {
  double rms_fx = 0, rms_fz = 0;   // N, over the data-zone samples
  std::size_t n_force = 0;
  double rms_profile = 0;          // m, over every station point with a simulated value
  std::size_t n_profile = 0;
};
FitStatistics fit_statistics(const AlignedForce& force, const std::vector<AlignedProfile>& profiles);

struct NestedFTest {
  double f = 0;
  double df1 = 0, df2 = 0;
  double p_value = 1;              // P(F(df1, df2) >= f)
};
// See the top. Requires 0 <= params_base < params_extended < n_eff, rss_extended > 0 and
// rss_base >= 0 (std::invalid_argument otherwise); a base RSS below the extended one gives F = 0.
NestedFTest nested_f_test(double rss_base, double rss_extended, int params_base,
                          int params_extended, double n_eff);

// Deterministic fit / held-out halves. Stations in increasing x alternate fit, held-out, fit, ...
// (one station: fit only). The data zone is cut into travel_blocks (>= 2) equal travel ranges
// that alternate fit, held-out, ...; a sample on a boundary belongs to the block after it (x1 to
// the last). Samples are recording force-row indices within the data zone.
struct FitHeldOutSplit {
  std::vector<double> fit_stations, held_stations;                 // m
  std::vector<std::pair<double, double>> fit_travel, held_travel;  // [from, to), m
  std::vector<std::size_t> fit_samples, held_samples;
};
FitHeldOutSplit split_fit_heldout(const Recording& rec, int travel_blocks = 4);

}  // namespace diagnosis
