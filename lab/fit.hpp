#pragma once
// Measurements of the virtual lab tests: least-squares lines, the angle of repose of a pile from
// its particles, the Mohr-Coulomb line of peak shear stresses. Pure functions of plain data.
#include <string>
#include <vector>

#include "dem/types.hpp"

namespace lab {

struct LineFit {
  double slope = 0, intercept = 0;   // y = slope x + intercept
  double r2 = 0;                     // coefficient of determination (1 for a perfect fit)
  std::size_t n = 0;
};
// Ordinary least squares of y on x; throws std::invalid_argument with fewer than 2 points or
// all x equal.
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// The angle of repose of a pile resting on the plane z = floor, around the vertical axis through
// (cx, cy).
//
// Surface extraction: for each of `planes` vertical planes through the axis (azimuths
// k pi / planes, k = 0..planes-1), the particles whose centres lie within `slab` of the plane are
// binned by their signed distance s along the plane (bins of width `bin`); the surface point of
// a bin is (bin centre, highest particle top z + r in it) -- the silhouette a photograph of a
// thin slice gives. Each plane has two flanks (s > 0 and s < 0).
// Radial extent of a flank: walking outward from the axis, the last occupied bin before
// `max_gap` consecutive empty bins (stray particles that rolled away are not the pile); R is the
// outer edge of that bin.
// Fit window: the surface points whose |s| lies in [fit_lo R, fit_hi R] (default 10 % - 90 %):
// the toe (a thin layer of particles) and the apex (rounded by the cylinder's footprint) are left
// out. The flank's line z = a + b |s| gives its angle atan(-b) (degrees; positive for a pile
// falling away from the axis). The angle of repose is the mean over all flanks.
struct PileOptions {
  int planes = 8;
  double slab = 0;      // m, half-thickness of the slice; 0 = one mean diameter
  double bin = 0;       // m; 0 = one mean diameter
  int max_gap = 2;
  double fit_lo = 0.1, fit_hi = 0.9;
  int min_points = 3;   // per flank, else the flank is left out (and counted)
};

struct FlankResult {
  int plane = 0;           // index
  double azimuth_deg = 0;  // of the plane; flank +1 along (cos, sin), -1 opposite
  int side = 1;
  std::vector<double> s, z;        // the flank's surface points (|s|, z), outward from the axis
  std::vector<char> used;          // in the fit window
  double extent = 0;               // R, m
  LineFit line;                    // z = intercept + slope |s|
  double angle_deg = 0;
  bool valid = false;
};

struct PileResult {
  std::vector<FlankResult> flanks;   // 2 per plane, plane-major
  std::vector<double> plane_angle_deg;   // mean of each plane's two flanks (NaN if none valid)
  double angle_deg = 0;              // mean over the valid flanks
  double angle_std_deg = 0;          // sample standard deviation over the valid flanks
  int valid_flanks = 0;
  double height = 0;                 // highest particle top above the floor, m
  double mean_extent = 0;            // mean R over the valid flanks, m
};

// Throws std::invalid_argument on bad options or when no flank could be fitted (names why).
PileResult measure_pile(const std::vector<dem::Vec3>& x, const std::vector<double>& radius, double cx, double cy,
                        double floor_z, double mean_diameter, const PileOptions& opt = {});

// Mohr-Coulomb line tau = c + sigma tan(phi) through (sigma, tau) pairs (Pa) by least squares.
struct MohrCoulomb {
  double cohesion = 0;          // Pa
  double friction_angle_deg = 0;
  double r2 = 0;
  std::size_t n = 0;
};
// Needs at least two distinct normal stresses (std::invalid_argument otherwise).
MohrCoulomb fit_mohr_coulomb(const std::vector<double>& sigma, const std::vector<double>& tau);

}  // namespace lab
