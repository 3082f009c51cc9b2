#include "calibration/regression.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace calibration {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double t_two_sided_p(double t, double df) {
  if (!(df > 0.0) || std::isnan(t)) return kNaN;
  if (std::isinf(t)) return 0.0;
  boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

double f_upper_p(double F, double df1, double df2) {
  if (!(df1 > 0.0) || !(df2 > 0.0) || std::isnan(F)) return kNaN;
  if (std::isinf(F)) return 0.0;
  if (F <= 0.0) return 1.0;
  boost::math::fisher_f dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, F));
}

const TermStats& FitResult::term(const std::string& name) const {
  for (const auto& t : terms)
    if (t.name == name) return t;
  throw std::out_of_range("fit has no term '" + name + "'");
}

FitResult fit_polynomial(const Eigen::MatrixXd& x_coded, const Eigen::VectorXd& y,
                         const std::vector<Term>& terms,
                         const std::vector<std::string>& factor_names, double replicate_tol) {
  const Eigen::Index n = x_coded.rows();
  const Eigen::Index p = static_cast<Eigen::Index>(terms.size());
  if (y.size() != n) throw std::invalid_argument("regression: response and design differ in rows");
  if (static_cast<Eigen::Index>(factor_names.size()) != x_coded.cols())
    throw std::invalid_argument("regression: factor names and design columns differ");
  if (!x_coded.allFinite() || !y.allFinite())
    throw std::invalid_argument("regression: design or response holds non-finite values");
  if (terms.empty() || terms.front().degree() != 0)
    throw std::invalid_argument("regression: the first term must be the intercept");
  if (n < p)
    throw std::invalid_argument("regression: " + std::to_string(n) + " runs cannot estimate " +
                                std::to_string(p) + " terms");

  const Eigen::MatrixXd X = model_matrix(terms, x_coded);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  qr.setThreshold(1e-10);
  if (qr.rank() < p)
    throw std::invalid_argument("regression: the design cannot estimate the model (rank " +
                                std::to_string(qr.rank()) + " < " + std::to_string(p) +
                                " terms)");
  const Eigen::VectorXd b = qr.solve(y);

  // (X'X)^-1 = V S^-2 V' and hat diagonal h_i = sum_k U_ik^2 from the thin SVD.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const Eigen::MatrixXd V = svd.matrixV();
  const Eigen::MatrixXd xtx_inv = V * s.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
  const Eigen::VectorXd h = svd.matrixU().rowwise().squaredNorm();

  FitResult f;
  f.model.factor_names = factor_names;
  f.model.terms = terms;
  f.model.coefficients = b;
  f.n = static_cast<int>(n);
  f.df_model = static_cast<int>(p - 1);
  f.df_residual = static_cast<int>(n - p);
  f.residuals = y - X * b;
  f.leverage = h;
  const double ybar = y.mean();
  f.ss_total = (y.array() - ybar).square().sum();
  f.ss_residual = f.residuals.squaredNorm();
  f.ss_model = f.ss_total - f.ss_residual;
  f.mse = f.df_residual > 0 ? f.ss_residual / f.df_residual : kNaN;
  f.r2 = f.ss_total > 0.0 ? f.ss_model / f.ss_total : kNaN;
  f.adj_r2 = (f.ss_total > 0.0 && f.df_residual > 0)
                 ? 1.0 - (f.ss_residual / f.df_residual) / (f.ss_total / static_cast<double>(n - 1))
                 : kNaN;
  if (f.df_model > 0 && f.df_residual > 0) {
    f.model_F = (f.ss_model / f.df_model) / f.mse;
    f.model_p = f_upper_p(f.model_F, f.df_model, f.df_residual);
  } else {
    f.model_F = kNaN;
    f.model_p = kNaN;
  }

  // PRESS: leave-one-out residuals e_i / (1 - h_i). A run with h_i = 1 has no such residual.
  double press = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = 1.0 - h(i);
    if (d <= 1e-12) {
      press = kNaN;
      break;
    }
    press += std::pow(f.residuals(i) / d, 2);
  }
  f.press = press;
  f.pred_r2 = (std::isfinite(press) && f.ss_total > 0.0) ? 1.0 - press / f.ss_total : kNaN;

  const auto names = f.model.term_names();
  for (Eigen::Index j = 0; j < p; ++j) {
    TermStats ts;
    ts.name = names[static_cast<std::size_t>(j)];
    ts.coefficient = b(j);
    if (f.df_residual > 0) {
      ts.std_error = std::sqrt(f.mse * xtx_inv(j, j));
      ts.t = ts.std_error > 0.0 ? b(j) / ts.std_error
                                : (b(j) == 0.0 ? 0.0 : std::copysign(INFINITY, b(j)));
      ts.F = ts.t * ts.t;
      ts.p = t_two_sided_p(ts.t, f.df_residual);
      ts.ss_partial = b(j) * b(j) / xtx_inv(j, j);
    } else {
      ts.std_error = ts.t = ts.F = ts.p = kNaN;
      ts.ss_partial = b(j) * b(j) / xtx_inv(j, j);
    }
    f.terms.push_back(ts);
  }

  // Pure error from groups of identical settings.
  std::vector<int> group(static_cast<std::size_t>(n), -1);
  int n_groups = 0;
  double ss_pe = 0.0;
  int df_pe = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (group[static_cast<std::size_t>(i)] >= 0) continue;
    std::vector<Eigen::Index> members{i};
    group[static_cast<std::size_t>(i)] = n_groups;
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (group[static_cast<std::size_t>(j)] < 0 &&
          (x_coded.row(i) - x_coded.row(j)).cwiseAbs().maxCoeff() <= replicate_tol) {
        group[static_cast<std::size_t>(j)] = n_groups;
        members.push_back(j);
      }
    ++n_groups;
    if (members.size() > 1) {
      double m = 0.0;
      for (auto r : members) m += y(r);
      m /= static_cast<double>(members.size());
      for (auto r : members) ss_pe += std::pow(y(r) - m, 2);
      df_pe += static_cast<int>(members.size()) - 1;
    }
  }
  const int df_lof = f.df_residual - df_pe;
  if (df_pe > 0 && df_lof > 0) {
    LackOfFit l;
    l.df_pure_error = df_pe;
    l.df_lack_of_fit = df_lof;
    l.ss_pure_error = ss_pe;
    l.ss_lack_of_fit = std::max(0.0, f.ss_residual - ss_pe);
    l.F = ss_pe > 0.0 ? (l.ss_lack_of_fit / df_lof) / (ss_pe / df_pe) : kNaN;
    l.p = f_upper_p(l.F, df_lof, df_pe);
    f.lack_of_fit = l;
  }
  return f;
}

}  // namespace calibration
