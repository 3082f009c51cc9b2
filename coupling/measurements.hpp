#pragma once
// Trench measurements (README "Measurements"): surface profiles across the track at stations
// along it, trench width at the original surface level, side-ridge heights, and the trench and
// ridge cross-section areas as a mass-balance check. Pure functions of particle data, so they
// are tested on synthetic profiles.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "dem/types.hpp"

namespace coupling {

struct Profile {
  double station_x = 0;          // m
  std::vector<double> y;         // bin centres, m
  std::vector<double> z;         // surface height (top of the highest particle in the bin), m; NaN = empty bin
};

struct ProfileOptions {
  double half_window = 0.01;     // particles with |x - station| < half_window, m
  double bin_width = 0.005;      // m
  double y_min = -0.3, y_max = 0.3;
};

// Surface profile from particle tops (z + r) binned across the track.
Profile surface_profile(std::span<const dem::Vec3> x, std::span<const double> r, double station_x,
                        const ProfileOptions& o);

struct ProfileMeasure {
  double station_x = 0;
  double width = NAN;            // trench opening at z = z0 (original surface), m
  double left_edge = NAN, right_edge = NAN;   // y of the two crossings, m
  double ridge_left = NAN, ridge_right = NAN; // highest point of each side ridge above z0, m
  double ridge_height = NAN;     // mean of the two sides, m
  double trench_area = 0;        // area below z0 between the edges, m^2
  double ridge_area = 0;         // area above z0 outside the edges (within ridge_search), m^2
  double centre_height = NAN;    // surface on the centre line above z0, m, valid or not (> 0: soil
                                 // stands over the track, where a trench would be; NaN = empty bin)
  bool valid = false;
};

struct MeasureOptions {
  double z0 = 0;                 // original free surface
  double centre_y = 0;           // tool centre line
  double ridge_search = 0.25;    // how far beyond each edge a ridge is looked for, m
};

// Width: walking out from the centre line, the first crossing of z0 on each side (linear
// interpolation between bins); ridge height: the highest point within ridge_search beyond each
// crossing. Empty bins are skipped (treated as unknown, not as holes).
ProfileMeasure measure_profile(const Profile& p, const MeasureOptions& o);

// n stations drawn uniformly in [x0, x1] from the seed, sorted.
std::vector<double> random_stations(double x0, double x1, int n, std::uint64_t seed);

}  // namespace coupling
