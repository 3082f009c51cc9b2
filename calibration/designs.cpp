#include "calibration/designs.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace calibration {

namespace {

// Generator rows of Plackett & Burman (1946) as given in standard DOE texts.
const char* pb_generator(int runs) {
  switch (runs) {
    case 12: return "++-+++---+-";
    case 20: return "++--++++-+-+----++-";
    case 24: return "+++++-+-++--++--+-+----";
    default: return nullptr;
  }
}

}  // namespace

Eigen::MatrixXd plackett_burman(int runs) {
  const char* gen = pb_generator(runs);
  if (!gen)
    throw std::invalid_argument("Plackett-Burman design: " + std::to_string(runs) +
                                " runs not supported (12, 20 or 24)");
  const int m = runs - 1;
  Eigen::MatrixXd d(runs, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) d(i, j) = gen[((j - i) % m + m) % m] == '+' ? 1.0 : -1.0;
  d.row(m).setConstant(-1.0);
  return d;
}

Eigen::MatrixXd full_factorial(int k) {
  if (k < 1 || k > 20) throw std::invalid_argument("full factorial: k must be in 1..20");
  const int n = 1 << k;
  Eigen::MatrixXd d(n, k);
  for (int r = 0; r < n; ++r)
    for (int j = 0; j < k; ++j) d(r, j) = ((r >> j) & 1) ? 1.0 : -1.0;
  return d;
}

double rotatable_alpha(int k) {
  if (k < 1 || k > 20) throw std::invalid_argument("rotatable alpha: k must be in 1..20");
  return std::pow(std::ldexp(1.0, k), 0.25);
}

Eigen::MatrixXd central_composite(int k, int n_centre, std::optional<double> alpha) {
  if (k < 2) throw std::invalid_argument("central composite design: k must be >= 2");
  if (n_centre < 0) throw std::invalid_argument("central composite design: n_centre < 0");
  const double a = alpha ? *alpha : rotatable_alpha(k);
  if (!(a > 0.0) || !std::isfinite(a))
    throw std::invalid_argument("central composite design: alpha must be finite and > 0");
  const Eigen::MatrixXd f = full_factorial(k);
  const int nf = static_cast<int>(f.rows());
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(nf + 2 * k + n_centre, k);
  d.topRows(nf) = f;
  for (int j = 0; j < k; ++j) {
    d(nf + 2 * j, j) = -a;
    d(nf + 2 * j + 1, j) = a;
  }
  return d;
}

Eigen::MatrixXd box_behnken(int k, int n_centre) {
  if (k < 3) throw std::invalid_argument("Box-Behnken design: k must be >= 3");
  if (n_centre < 0) throw std::invalid_argument("Box-Behnken design: n_centre < 0");
  const int pairs = k * (k - 1) / 2;
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4 * pairs + n_centre, k);
  int r = 0;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j)
      for (int s = 0; s < 4; ++s, ++r) {
        d(r, i) = (s & 1) ? 1.0 : -1.0;
        d(r, j) = (s & 2) ? 1.0 : -1.0;
      }
  return d;
}

Eigen::MatrixXd steepest_ascent_path(const Eigen::VectorXd& gradient, const Eigen::VectorXd& origin,
                                     int lead_factor, double lead_step, int n_steps, bool ascent) {
  const auto k = gradient.size();
  if (origin.size() != k)
    throw std::invalid_argument("steepest ascent: origin and gradient differ in size");
  if (lead_factor < 0 || lead_factor >= k)
    throw std::invalid_argument("steepest ascent: lead factor out of range");
  if (n_steps < 0) throw std::invalid_argument("steepest ascent: n_steps < 0");
  if (!gradient.allFinite()) throw std::invalid_argument("steepest ascent: gradient not finite");
  const double g_lead = gradient(lead_factor);
  if (g_lead == 0.0)
    throw std::invalid_argument("steepest ascent: lead factor has a zero gradient component");
  // delta = c * gradient (ascent) or -c * gradient (descent), c > 0, |delta_lead| = |lead_step|.
  const double c = std::abs(lead_step) / std::abs(g_lead);
  const Eigen::VectorXd delta = (ascent ? c : -c) * gradient;
  Eigen::MatrixXd path(n_steps + 1, k);
  for (int s = 0; s <= n_steps; ++s) path.row(s) = (origin + s * delta).transpose();
  return path;
}

}  // namespace calibration
