// Profile measurements on synthetic surfaces with known trench width and ridge height.
#include <catch2/catch.hpp>
#include <cmath>

#include "coupling/measurements.hpp"

using namespace coupling;
using Catch::Matchers::WithinAbs;

namespace {
// A trapezoidal trench of top width w and depth d between two triangular ridges of height h and
// base b, sampled as a dense layer of small "particles" whose tops follow the surface.
struct Synthetic {
  std::vector<dem::Vec3> x;
  std::vector<double> r;
};
double surface(double y, double w, double d, double h, double b, double yc) {
  const double a = std::abs(y - yc);
  if (a < w / 2 - d) return -d;                       // flat bottom, 45 degree walls
  if (a < w / 2) return -(w / 2 - a);                 // wall
  if (a < w / 2 + b / 2) return h * (a - w / 2) / (b / 2);   // ridge rising
  if (a < w / 2 + b) return h * (w / 2 + b - a) / (b / 2);   // ridge falling
  return 0.0;
}
Synthetic make(double w, double d, double h, double b, double yc, double step = 0.0005) {
  Synthetic s;
  const double r = 0.0002;
  for (double x = 0.45; x <= 0.55; x += 0.002)
    for (double y = -0.3; y <= 0.3; y += step) {
      s.x.emplace_back(x, y, surface(y, w, d, h, b, yc) - r);
      s.r.push_back(r);
      s.x.emplace_back(x, y, surface(y, w, d, h, b, yc) - 0.02);   // buried particle: never the top
      s.r.push_back(r);
    }
  return s;
}
}  // namespace

TEST_CASE("trench width and ridge height of synthetic profiles", "[coupling][measure]") {
  for (auto [w, d, h, yc] : {std::tuple{0.25, 0.18, 0.05, 0.0}, std::tuple{0.2, 0.1, 0.03, 0.02}, std::tuple{0.3, 0.12, 0.02, -0.03}}) {
    const double b = 0.12;
    auto s = make(w, d, h, b, yc);
    ProfileOptions po;
    po.bin_width = 0.002;
    po.half_window = 0.01;
    Profile p = surface_profile(s.x, s.r, 0.5, po);
    MeasureOptions mo;
    mo.centre_y = yc;
    ProfileMeasure m = measure_profile(p, mo);
    REQUIRE(m.valid);
    // bins of 2 mm: width to within a bin, heights to within the slope over half a bin
    REQUIRE_THAT(m.width, WithinAbs(w, 0.002));
    REQUIRE_THAT(m.left_edge, WithinAbs(yc - w / 2, 0.002));
    REQUIRE_THAT(m.ridge_height, WithinAbs(h, 0.002));
    // areas: the trench below z0 (a trapezoid, or a V when the 45 degree walls meet) and two
    // triangles of h b / 2
    const double hw = std::min(w / 2, d);
    const double trench = (w / 2 > d) ? (2 * w - 2 * d) * d / 2 : hw * hw;
    REQUIRE_THAT(m.trench_area, WithinAbs(trench, 0.02 * trench));
    REQUIRE_THAT(m.ridge_area, WithinAbs(h * b, 0.03 * h * b + 1e-6));
    // the trench bottom on the centre line (the V of the 45 degree walls where they meet above d);
    // the highest top in a 2 mm bin lies up to one bin up the slope
    REQUIRE_THAT(m.centre_height, WithinAbs(-std::min(d, w / 2), 0.0025));
  }
}

TEST_CASE("no trench, asymmetric ridges and empty bins", "[coupling][measure]") {
  // flat undisturbed surface: no crossing, not valid
  std::vector<dem::Vec3> x;
  std::vector<double> r;
  for (double y = -0.3; y <= 0.3; y += 0.001) {
    x.emplace_back(0.5, y, -0.001);
    r.push_back(0.001);
  }
  ProfileOptions po;
  po.bin_width = 0.004;
  REQUIRE_FALSE(measure_profile(surface_profile(x, r, 0.5, po), {}).valid);
  // a slab lifted over the track: no trench, and the centre line says how high the soil stands
  {
    std::vector<dem::Vec3> xs = x;
    for (auto& p : xs)
      if (std::abs(p.y()) < 0.2) p.z() += 0.3;
    const ProfileMeasure ms = measure_profile(surface_profile(xs, r, 0.5, po), {});
    REQUIRE_FALSE(ms.valid);
    REQUIRE_THAT(ms.centre_height, WithinAbs(0.3, 1e-9));
  }
  // particles outside the window are ignored
  Profile far = surface_profile(x, r, 0.7, po);
  for (double z : far.z) REQUIRE(std::isnan(z));
  // one ridge higher than the other: the mean is reported, each side kept
  auto s = make(0.25, 0.1, 0.04, 0.1, 0.0);
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.x[i].y() > 0.125 && s.x[i].z() > -0.01) s.x[i].z() *= 0.5;
  // punch empty bins into the trench bottom: they are skipped, not read as holes
  std::vector<dem::Vec3> x2;
  std::vector<double> r2;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!(std::abs(s.x[i].y() - 0.01) < 0.003)) {
      x2.push_back(s.x[i]);
      r2.push_back(s.r[i]);
    }
  ProfileOptions p2;
  p2.bin_width = 0.002;
  auto m = measure_profile(surface_profile(x2, r2, 0.5, p2), {});
  REQUIRE(m.valid);
  REQUIRE_THAT(m.ridge_left, WithinAbs(0.04, 0.002));
  REQUIRE_THAT(m.ridge_right, WithinAbs(0.02, 0.002));
  REQUIRE_THAT(m.ridge_height, WithinAbs(0.03, 0.002));
  REQUIRE_THAT(m.width, WithinAbs(0.25, 0.002));
}

TEST_CASE("stations are reproducible for a seed and lie in the data zone", "[coupling][measure]") {
  auto a = random_stations(0.4, 0.8, 5, 42), b = random_stations(0.4, 0.8, 5, 42), c = random_stations(0.4, 0.8, 5, 43);
  REQUIRE(a == b);
  REQUIRE(a != c);
  for (double s : a) REQUIRE((s >= 0.4 && s <= 0.8));
  REQUIRE(std::is_sorted(a.begin(), a.end()));
}
