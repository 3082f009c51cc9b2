#pragma once
// Polynomial model terms in coded factors and their names ("1", "X3", "X3*X5", "X3^2").
#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace calibration {

enum class ModelKind { linear, interaction, quadratic };

// "linear", "interaction" (linear + two-factor interactions) or "quadratic" (interaction +
// pure squares). Throws std::invalid_argument otherwise.
ModelKind parse_model_kind(std::string_view s);
std::string to_string(ModelKind k);

// A monomial: the product over factors of x_j^powers[j]. All powers zero = the intercept.
struct Term {
  std::vector<int> powers;
  int degree() const;
  double eval(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // d/dx_j of the monomial at x.
  double derivative(const Eigen::Ref<const Eigen::VectorXd>& x, int j) const;
  std::string name(const std::vector<std::string>& factor_names) const;
};

// Terms in Design-Expert order: intercept; linear X1..Xk; interactions Xi*Xj (i<j,
// lexicographic); squares Xi^2.
std::vector<Term> model_terms(ModelKind kind, int k);

// Rows = runs, columns = terms.
Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& x_coded);

// A polynomial with coefficients over coded factors.
struct PolynomialModel {
  std::vector<std::string> factor_names;
  std::vector<Term> terms;
  Eigen::VectorXd coefficients;

  int factors() const { return static_cast<int>(factor_names.size()); }
  double predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  Eigen::VectorXd gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  std::vector<std::string> term_names() const;
  // Coefficient of the term with this name (e.g. "X3*X5"); throws std::out_of_range if absent.
  double coefficient(std::string_view term_name) const;
};

}  // namespace calibration
