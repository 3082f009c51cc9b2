#include "calibration/terms.hpp"

#include <cmath>
#include <stdexcept>

namespace calibration {

ModelKind parse_model_kind(std::string_view s) {
  if (s == "linear") return ModelKind::linear;
  if (s == "interaction") return ModelKind::interaction;
  if (s == "quadratic") return ModelKind::quadratic;
  throw std::invalid_argument("unknown model '" + std::string(s) +
                              "' (linear, interaction or quadratic)");
}

std::string to_string(ModelKind k) {
  switch (k) {
    case ModelKind::linear: return "linear";
    case ModelKind::interaction: return "interaction";
    case ModelKind::quadratic: return "quadratic";
  }
  return "?";
}

int Term::degree() const {
  int d = 0;
  for (int p : powers) d += p;
  return d;
}

double Term::eval(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double v = 1.0;
  for (std::size_t j = 0; j < powers.size(); ++j)
    for (int p = 0; p < powers[j]; ++p) v *= x(static_cast<Eigen::Index>(j));
  return v;
}

double Term::derivative(const Eigen::Ref<const Eigen::VectorXd>& x, int j) const {
  const int pj = powers[static_cast<std::size_t>(j)];
  if (pj == 0) return 0.0;
  double v = pj;
  for (std::size_t i = 0; i < powers.size(); ++i) {
    const int p = static_cast<int>(i) == j ? pj - 1 : powers[i];
    for (int q = 0; q < p; ++q) v *= x(static_cast<Eigen::Index>(i));
  }
  return v;
}

std::string Term::name(const std::vector<std::string>& factor_names) const {
  std::string s;
  for (std::size_t j = 0; j < powers.size(); ++j) {
    if (powers[j] == 0) continue;
    if (!s.empty()) s += '*';
    s += factor_names.at(j);
    if (powers[j] > 1) s += '^' + std::to_string(powers[j]);
  }
  return s.empty() ? "1" : s;
}

std::vector<Term> model_terms(ModelKind kind, int k) {
  if (k < 1) throw std::invalid_argument("model needs at least one factor");
  const auto zero = std::vector<int>(static_cast<std::size_t>(k), 0);
  std::vector<Term> t{Term{zero}};
  for (int j = 0; j < k; ++j) {
    Term m{zero};
    m.powers[static_cast<std::size_t>(j)] = 1;
    t.push_back(m);
  }
  if (kind == ModelKind::linear) return t;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) {
      Term m{zero};
      m.powers[static_cast<std::size_t>(i)] = 1;
      m.powers[static_cast<std::size_t>(j)] = 1;
      t.push_back(m);
    }
  if (kind == ModelKind::interaction) return t;
  for (int j = 0; j < k; ++j) {
    Term m{zero};
    m.powers[static_cast<std::size_t>(j)] = 2;
    t.push_back(m);
  }
  return t;
}

Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& x_coded) {
  Eigen::MatrixXd m(x_coded.rows(), static_cast<Eigen::Index>(terms.size()));
  for (Eigen::Index r = 0; r < x_coded.rows(); ++r) {
    const Eigen::VectorXd x = x_coded.row(r).transpose();
    for (std::size_t c = 0; c < terms.size(); ++c) {
      if (terms[c].powers.size() != static_cast<std::size_t>(x.size()))
        throw std::invalid_argument("model term and design differ in factor count");
      m(r, static_cast<Eigen::Index>(c)) = terms[c].eval(x);
    }
  }
  return m;
}

double PolynomialModel::predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double y = 0.0;
  for (std::size_t c = 0; c < terms.size(); ++c)
    y += coefficients(static_cast<Eigen::Index>(c)) * terms[c].eval(x);
  return y;
}

Eigen::VectorXd PolynomialModel::gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (std::size_t c = 0; c < terms.size(); ++c)
    for (int j = 0; j < x.size(); ++j)
      g(j) += coefficients(static_cast<Eigen::Index>(c)) * terms[c].derivative(x, j);
  return g;
}

std::vector<std::string> PolynomialModel::term_names() const {
  std::vector<std::string> n;
  for (const auto& t : terms) n.push_back(t.name(factor_names));
  return n;
}

double PolynomialModel::coefficient(std::string_view term_name) const {
  for (std::size_t c = 0; c < terms.size(); ++c)
    if (terms[c].name(factor_names) == term_name)
      return coefficients(static_cast<Eigen::Index>(c));
  throw std::out_of_range("model has no term '" + std::string(term_name) + "'");
}

}  // namespace calibration
