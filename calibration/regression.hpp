#pragma once
// Least-squares polynomial regression in coded units with an ANOVA in the style of
// response-surface texts (Montgomery, Design and Analysis of Experiments; Myers & Montgomery).
#include "calibration/terms.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calibration {

struct TermStats {
  std::string name;
  double coefficient = 0.0;
  double std_error = 0.0;  // sqrt(MSE * (X'X)^-1_jj)
  double t = 0.0;          // coefficient / std_error, df = residual df
  double F = 0.0;          // partial (type III) F of the term = t^2
  double p = 0.0;          // two-sided p of t (= p of F(1, df_resid))
  double ss_partial = 0.0; // F * MSE
};

struct LackOfFit {
  int df_lack_of_fit = 0;
  int df_pure_error = 0;
  double ss_lack_of_fit = 0.0;
  double ss_pure_error = 0.0;
  double F = 0.0;
  double p = 0.0;
};

struct FitResult {
  PolynomialModel model;       // coefficients in coded units
  std::vector<TermStats> terms;
  int n = 0;                   // runs
  int df_model = 0;            // terms - 1 (the intercept is not counted)
  int df_residual = 0;
  double ss_total = 0.0;       // corrected (about the mean)
  double ss_model = 0.0;
  double ss_residual = 0.0;
  double mse = 0.0;
  double model_F = 0.0;
  double model_p = 0.0;
  double r2 = 0.0;
  double adj_r2 = 0.0;
  double press = 0.0;
  double pred_r2 = 0.0;        // 1 - PRESS / SS_total
  std::optional<LackOfFit> lack_of_fit;  // only when replicated points leave df for both parts
  Eigen::VectorXd residuals;
  Eigen::VectorXd leverage;    // diagonal of the hat matrix

  const TermStats& term(const std::string& name) const;  // throws std::out_of_range
};

// Fits y = sum_j b_j term_j(x) by least squares (column-pivoted Householder QR for the
// coefficients, thin SVD for (X'X)^-1 and the hat matrix). The first term must be the
// intercept. Rows whose coded settings agree within `replicate_tol` (max-norm) are replicates
// for the pure-error sum of squares. Throws std::invalid_argument when the design cannot
// estimate the model (fewer runs than terms, rank deficiency, non-finite data).
FitResult fit_polynomial(const Eigen::MatrixXd& x_coded, const Eigen::VectorXd& y,
                         const std::vector<Term>& terms,
                         const std::vector<std::string>& factor_names,
                         double replicate_tol = 1e-9);

inline FitResult fit_polynomial(const Eigen::MatrixXd& x_coded, const Eigen::VectorXd& y,
                                ModelKind kind, const std::vector<std::string>& factor_names,
                                double replicate_tol = 1e-9) {
  return fit_polynomial(x_coded, y, model_terms(kind, static_cast<int>(x_coded.cols())),
                        factor_names, replicate_tol);
}

// Upper-tail probabilities (Boost.Math). Two-sided for t.
double t_two_sided_p(double t, double df);
double f_upper_p(double F, double df1, double df2);

}  // namespace calibration
