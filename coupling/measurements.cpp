#include "coupling/measurements.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace coupling {

Profile surface_profile(std::span<const dem::Vec3> x, std::span<const double> r, double station_x,
                        const ProfileOptions& o) {
  Profile p;
  p.station_x = station_x;
  const int nb = std::max(1, static_cast<int>(std::ceil((o.y_max - o.y_min) / o.bin_width)));
  p.y.resize(nb);
  p.z.assign(nb, NAN);
  for (int b = 0; b < nb; ++b) p.y[b] = o.y_min + (b + 0.5) * o.bin_width;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::abs(x[i].x() - station_x) >= o.half_window) continue;
    const int b = static_cast<int>(std::floor((x[i].y() - o.y_min) / o.bin_width));
    if (b < 0 || b >= nb) continue;
    const double top = x[i].z() + r[i];
    if (std::isnan(p.z[b]) || top > p.z[b]) p.z[b] = top;
  }
  return p;
}

ProfileMeasure measure_profile(const Profile& p, const MeasureOptions& o) {
  ProfileMeasure m;
  m.station_x = p.station_x;
  const int nb = static_cast<int>(p.y.size());
  if (nb < 3) return m;
  // centre bin
  int c = 0;
  for (int b = 0; b < nb; ++b)
    if (std::abs(p.y[b] - o.centre_y) < std::abs(p.y[c] - o.centre_y)) c = b;
  m.centre_height = p.z[c] - o.z0;
  // walk outwards to the first bin at or above z0; interpolate the crossing with the last
  // known bin below
  auto crossing = [&](int dir, double& edge, int& edge_bin) {
    int last_below = -1;
    for (int b = c; b >= 0 && b < nb; b += dir) {
      if (std::isnan(p.z[b])) continue;
      if (p.z[b] >= o.z0) {
        if (last_below < 0) {   // the centre itself is not below the surface: no trench here
          edge = p.y[b];
          edge_bin = b;
          return false;
        }
        const double z1 = p.z[last_below], z2 = p.z[b];
        const double t = (o.z0 - z1) / (z2 - z1);
        edge = p.y[last_below] + t * (p.y[b] - p.y[last_below]);
        edge_bin = b;
        return true;
      }
      last_below = b;
    }
    return false;
  };
  int lb = -1, rb = -1;
  const bool okl = crossing(-1, m.left_edge, lb);
  const bool okr = crossing(+1, m.right_edge, rb);
  if (!okl || !okr) return m;
  m.width = m.right_edge - m.left_edge;
  double hl = -INFINITY, hr = -INFINITY;
  const double dy = p.y[1] - p.y[0];
  for (int b = 0; b < nb; ++b) {
    if (std::isnan(p.z[b])) continue;
    const double h = p.z[b] - o.z0;
    if (p.y[b] < m.left_edge && p.y[b] >= m.left_edge - o.ridge_search) {
      hl = std::max(hl, h);
      if (h > 0) m.ridge_area += h * dy;
    } else if (p.y[b] > m.right_edge && p.y[b] <= m.right_edge + o.ridge_search) {
      hr = std::max(hr, h);
      if (h > 0) m.ridge_area += h * dy;
    } else if (p.y[b] > m.left_edge && p.y[b] < m.right_edge && h < 0) {
      m.trench_area += -h * dy;
    }
  }
  if (!std::isfinite(hl) || !std::isfinite(hr)) return m;
  m.ridge_left = hl;
  m.ridge_right = hr;
  m.ridge_height = 0.5 * (hl + hr);
  m.valid = true;
  return m;
}

std::vector<double> random_stations(double x0, double x1, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(x0, x1);
  std::vector<double> s(n);
  for (auto& v : s) v = u(rng);
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace coupling
