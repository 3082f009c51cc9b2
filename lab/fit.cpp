#include "lab/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

namespace lab {

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in length");
  const std::size_t n = x.size();
  if (n < 2) throw std::invalid_argument("fit_line: at least 2 points are needed, got " + std::to_string(n));
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0)) throw std::invalid_argument("fit_line: all x are equal");
  LineFit f;
  f.n = n;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double ssr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = y[i] - (f.intercept + f.slope * x[i]);
    ssr += e * e;
  }
  f.r2 = syy > 0 ? 1.0 - ssr / syy : 1.0;
  return f;
}

PileResult measure_pile(const std::vector<dem::Vec3>& x, const std::vector<double>& radius, double cx, double cy,
                        double floor_z, double mean_diameter, const PileOptions& o) {
  if (x.size() != radius.size()) throw std::invalid_argument("measure_pile: positions and radii differ in length");
  if (o.planes < 1) throw std::invalid_argument("measure_pile: planes must be >= 1");
  if (!(o.fit_lo >= 0 && o.fit_hi <= 1 && o.fit_lo < o.fit_hi))
    throw std::invalid_argument("measure_pile: the fit window needs 0 <= fit_lo < fit_hi <= 1");
  if (!(mean_diameter > 0)) throw std::invalid_argument("measure_pile: mean diameter must be > 0");
  const double slab = o.slab > 0 ? o.slab : mean_diameter;
  const double bin = o.bin > 0 ? o.bin : mean_diameter;
  PileResult res;
  for (std::size_t i = 0; i < x.size(); ++i) res.height = std::max(res.height, x[i].z() + radius[i] - floor_z);
  double sum = 0, sum2 = 0, ext = 0;
  for (int k = 0; k < o.planes; ++k) {
    const double az = std::numbers::pi * k / o.planes;
    const double ux = std::cos(az), uy = std::sin(az);
    std::map<long, double> top[2];   // bin index (>= 0, outward) -> highest top
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double dx = x[i].x() - cx, dy = x[i].y() - cy;
      const double s = dx * ux + dy * uy, t = -dx * uy + dy * ux;
      if (std::abs(t) > slab) continue;
      const int side = s >= 0 ? 0 : 1;
      const long b = static_cast<long>(std::floor(std::abs(s) / bin));
      const double zt = x[i].z() + radius[i];
      auto it = top[side].find(b);
      if (it == top[side].end()) top[side][b] = zt;
      else it->second = std::max(it->second, zt);
    }
    double plane_sum = 0;
    int plane_n = 0;
    for (int side = 0; side < 2; ++side) {
      FlankResult f;
      f.plane = k;
      f.azimuth_deg = 180.0 * k / o.planes;
      f.side = side == 0 ? 1 : -1;
      long last = -1, gap = 0;
      for (long b = 0;; ++b) {
        if (top[side].count(b)) {
          last = b;
          gap = 0;
        } else if (++gap > o.max_gap || top[side].empty() || b > top[side].rbegin()->first) {
          break;
        }
      }
      for (const auto& [b, zt] : top[side]) {
        if (b > last) break;
        f.s.push_back((b + 0.5) * bin);
        f.z.push_back(zt);
      }
      f.extent = (last + 1) * bin;
      std::vector<double> fs, fz;
      f.used.assign(f.s.size(), 0);
      for (std::size_t q = 0; q < f.s.size(); ++q)
        if (f.s[q] >= o.fit_lo * f.extent && f.s[q] <= o.fit_hi * f.extent) {
          f.used[q] = 1;
          fs.push_back(f.s[q]);
          fz.push_back(f.z[q]);
        }
      if (static_cast<int>(fs.size()) >= std::max(2, o.min_points)) {
        f.line = fit_line(fs, fz);
        f.angle_deg = std::atan(-f.line.slope) * 180.0 / std::numbers::pi;
        f.valid = true;
        sum += f.angle_deg;
        sum2 += f.angle_deg * f.angle_deg;
        ext += f.extent;
        ++res.valid_flanks;
        plane_sum += f.angle_deg;
        ++plane_n;
      }
      res.flanks.push_back(std::move(f));
    }
    res.plane_angle_deg.push_back(plane_n ? plane_sum / plane_n : std::numeric_limits<double>::quiet_NaN());
  }
  if (res.valid_flanks == 0)
    throw std::invalid_argument("measure_pile: no flank has " + std::to_string(std::max(2, o.min_points)) +
                                " surface points in its fit window (pile too small for the bin width?)");
  const int n = res.valid_flanks;
  res.angle_deg = sum / n;
  res.angle_std_deg = n > 1 ? std::sqrt(std::max(0.0, (sum2 - n * res.angle_deg * res.angle_deg) / (n - 1))) : 0.0;
  res.mean_extent = ext / n;
  return res;
}

MohrCoulomb fit_mohr_coulomb(const std::vector<double>& sigma, const std::vector<double>& tau) {
  if (sigma.size() != tau.size()) throw std::invalid_argument("Mohr-Coulomb fit: sigma and tau differ in length");
  const LineFit f = fit_line(sigma, tau);   // throws for < 2 points or one normal stress
  MohrCoulomb m;
  m.cohesion = f.intercept;
  m.friction_angle_deg = std::atan(f.slope) * 180.0 / std::numbers::pi;
  m.r2 = f.r2;
  m.n = f.n;
  return m;
}

}  // namespace lab
