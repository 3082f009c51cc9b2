#include "dem/terms/damping_tsuji.hpp"

#include <algorithm>
#include <map>
#include <mutex>

namespace dem::terms {

// Dimensionless normal impact: m = 1, Hertz k = 1 (F = x^1.5), approach speed 1.
// S_n = dF/dx = 1.5 x^0.5, damping force = kC beta sqrt(1.5) x^0.25 v. The rebound ends when
// the overlap returns to zero or the (clamped) total force vanishes while separating.
double DampingTsuji::impact_restitution(double beta) {
  const double c = kC * beta * std::sqrt(1.5);
  auto acc = [c](double x, double v) {
    if (x <= 0) return 0.0;
    double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
    return -std::max(f, 0.0);
  };
  // contact duration of the undamped impact is about 3.2 in these units; 20000 RK4 steps
  const double dt = 2e-4;
  double x = 0, v = 1;
  for (int it = 0; it < 400000; ++it) {
    double k1x = v, k1v = acc(x, v);
    double k2x = v + 0.5 * dt * k1v, k2v = acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
    double k3x = v + 0.5 * dt * k2v, k3v = acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
    double k4x = v + dt * k3v, k4v = acc(x + dt * k3x, v + dt * k3v);
    double xn = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    double vn = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (xn <= 0) {  // interpolate the crossing speed linearly
      return -vn;
    }
    x = xn;
    v = vn;
    if (v < 0 && acc(x, v) == 0.0) return -v;   // separated by force before the overlap closed
  }
  return 0.0;
}

double DampingTsuji::beta_exact(double e) {
  if (e >= 1.0) return 0.0;
  static std::mutex mu;
  static std::map<double, double> cache;
  std::lock_guard<std::mutex> lock(mu);
  if (auto it = cache.find(e); it != cache.end()) return it->second;
  // restitution decreases monotonically with beta; bracket then bisect
  double lo = 0, hi = 1;
  while (impact_restitution(hi) > e && hi < 1e6) hi *= 2;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    if (impact_restitution(mid) > e) lo = mid; else hi = mid;
  }
  double b = 0.5 * (lo + hi);
  cache[e] = b;
  return b;
}

}  // namespace dem::terms
