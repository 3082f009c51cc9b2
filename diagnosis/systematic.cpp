#include "diagnosis/systematic.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace diagnosis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::MatrixXd cov_matrix(const Blocks& b) {
  const Eigen::Index J = static_cast<Eigen::Index>(b.size());
  Eigen::MatrixXd C(J, J);
  for (Eigen::Index i = 0; i < J; ++i)
    for (Eigen::Index j = 0; j < J; ++j) C(i, j) = b.cov[static_cast<std::size_t>(i * J + j)];
  return C;
}

// w = L^-1 b with C = L L' (L lower): white under the noise
Eigen::VectorXd whiten(const Blocks& b, const Eigen::LLT<Eigen::MatrixXd>& llt) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(b.size()));
  for (std::size_t j = 0; j < b.size(); ++j) v(static_cast<Eigen::Index>(j)) = b.mean[j];
  return llt.matrixL().solve(v);
}

Eigen::LLT<Eigen::MatrixXd> factor(const Blocks& b) {
  Eigen::LLT<Eigen::MatrixXd> llt(cov_matrix(b));
  if (llt.info() != Eigen::Success) throw std::invalid_argument("systematic residual: the blocks' noise covariance is not positive definite");
  return llt;
}

}  // namespace

std::size_t block_length(double rho, double correlation_lengths) {
  const double r = std::clamp(rho, 0.0, 0.999);
  const double tau = (1 + r) / (1 - r);
  return static_cast<std::size_t>(std::max(1.0, std::ceil(correlation_lengths * tau - 1e-9)));
}

Blocks make_blocks(const BlockSeries& s, std::size_t m) {
  const std::size_t n = s.residual.size();
  if (s.sd.size() != n || (!s.group.empty() && s.group.size() != n) || (!s.pos.empty() && s.pos.size() != n))
    throw std::invalid_argument("make_blocks: residual, sd, group and pos differ in size");
  if (!(s.rho >= 0 && s.rho < 1)) throw std::invalid_argument("make_blocks: rho must lie in [0, 1)");
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(s.residual[k]) || !(s.sd[k] > 0) || !std::isfinite(s.sd[k]))
      throw std::invalid_argument("make_blocks: a residual that is not finite or a noise sd that is not positive");
  m = std::max<std::size_t>(1, m);
  Blocks b;
  std::size_t a = 0;
  while (a < n) {
    std::size_t e = a;   // the run of one group: [a, e]
    while (e + 1 < n && (s.group.empty() || s.group[e + 1] == s.group[a])) ++e;
    const std::size_t len = e - a + 1;
    const std::size_t J = std::max<std::size_t>(1, len / m);
    for (std::size_t j = 0; j < J; ++j) {
      const std::size_t f = a + j * len / J, l = a + (j + 1) * len / J - 1;
      b.first.push_back(f);
      b.last.push_back(l);
      b.from.push_back(s.pos.empty() ? kNaN : s.pos[f]);
      b.to.push_back(s.pos.empty() ? kNaN : s.pos[l]);
    }
    a = e + 1;
  }
  const std::size_t J = b.first.size();
  b.mean.assign(J, 0.0);
  for (std::size_t j = 0; j < J; ++j) {
    double sum = 0;
    for (std::size_t k = b.first[j]; k <= b.last[j]; ++k) sum += s.residual[k];
    b.mean[j] = sum / static_cast<double>(b.last[j] - b.first[j] + 1);
  }
  // covariance of the block means: (1/(m_i m_j)) sum s_a s_b rho^|a - b| (points of one series);
  // rho^|a-b| below 1e-12 is dropped
  b.cov.assign(J * J, 0.0);
  const double reach = s.rho > 0 ? std::ceil(std::log(1e-12) / std::log(s.rho)) : 0.0;
  for (std::size_t i = 0; i < J; ++i)
    for (std::size_t j = i; j < J; ++j) {
      if (j > i && static_cast<double>(b.first[j]) - static_cast<double>(b.last[i]) > reach) break;
      double sum = 0;
      for (std::size_t p = b.first[i]; p <= b.last[i]; ++p)
        for (std::size_t q = b.first[j]; q <= b.last[j]; ++q) {
          const double lag = std::abs(static_cast<double>(p) - static_cast<double>(q));
          if (lag > reach) continue;
          sum += s.sd[p] * s.sd[q] * (lag == 0 ? 1.0 : std::pow(s.rho, lag));
        }
      const double c = sum / (static_cast<double>(b.last[i] - b.first[i] + 1) * static_cast<double>(b.last[j] - b.first[j] + 1));
      b.cov[i * J + j] = b.cov[j * J + i] = c;
    }
  return b;
}

Blocks same_blocks(const Blocks& b, const std::vector<double>& residual) {
  Blocks o = b;
  for (std::size_t j = 0; j < b.size(); ++j) {
    if (b.last[j] >= residual.size()) throw std::invalid_argument("same_blocks: the residual is shorter than the blocks");
    double sum = 0;
    for (std::size_t k = b.first[j]; k <= b.last[j]; ++k) {
      if (!std::isfinite(residual[k])) throw std::invalid_argument("same_blocks: a residual that is not finite");
      sum += residual[k];
    }
    o.mean[j] = sum / static_cast<double>(b.last[j] - b.first[j] + 1);
  }
  return o;
}

SystematicResidual systematic_residual(const Blocks& b) {
  SystematicResidual r = pooled_systematic({&b});
  if (b.size() == 0) return r;
  double s2 = 0, m2 = 0, v2 = 0;
  for (std::size_t j = 0; j < b.size(); ++j) {
    m2 += b.mean[j] * b.mean[j];
    v2 += b.var(j);
    s2 += b.mean[j] * b.mean[j] - b.var(j);
  }
  const double J = static_cast<double>(b.size());
  r.rms = std::sqrt(std::max(0.0, s2 / J));
  r.raw_rms = std::sqrt(m2 / J);
  r.noise_rms = std::sqrt(v2 / J);
  return r;
}

SystematicResidual pooled_systematic(const std::vector<const Blocks*>& parts) {
  SystematicResidual r;
  for (const Blocks* b : parts) {
    if (!b || b->size() == 0) continue;
    const Eigen::VectorXd w = whiten(*b, factor(*b));
    r.chi2 += w.squaredNorm();
    r.blocks += static_cast<int>(b->size());
  }
  if (r.blocks > 0) r.p_noise = boost::math::cdf(boost::math::complement(boost::math::chi_squared(r.blocks), r.chi2));
  return r;
}

SystematicFallTest systematic_fall_test(const std::vector<const Blocks*>& base, const std::vector<const Blocks*>& model) {
  if (base.size() != model.size()) throw std::invalid_argument("systematic_fall_test: base and model differ in series");
  SystematicFallTest t;
  double wd = 0, dd = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    if (base[i]->size() != model[i]->size() || base[i]->cov != model[i]->cov)
      throw std::invalid_argument("systematic_fall_test: base and model are not on the same blocks");
    if (base[i]->size() == 0) continue;
    const auto llt = factor(*base[i]);
    const Eigen::VectorXd wb = whiten(*base[i], llt), wm = whiten(*model[i], llt);
    const Eigen::VectorXd d = wb - wm;
    t.chi2_base += wb.squaredNorm();
    t.chi2_model += wm.squaredNorm();
    wd += wb.dot(d);
    dd += d.squaredNorm();
    t.blocks += static_cast<int>(base[i]->size());
  }
  t.fall = t.chi2_base - t.chi2_model;
  if (dd > 0) {
    t.z = wd / std::sqrt(dd);
    t.p_value = 0.5 * std::erfc(t.z / std::sqrt(2.0));
  }
  return t;
}

}  // namespace diagnosis
