#pragma once
// A quadratic response surface with given coefficients, for the inverse-solve tests
// (test_inverse.cpp, test_envelope_solve.cpp).
#include <initializer_list>
#include <string>

#include "calibration/terms.hpp"

namespace calibration_test {

// y = sum_j c_j * term_j over the quadratic terms of k factors x1..xk (1, x1.., x1*x2.., x1^2..);
// the coefficients not given are 0.
inline calibration::PolynomialModel quadratic(int k, std::initializer_list<double> c) {
  calibration::PolynomialModel m;
  for (int j = 0; j < k; ++j) {
    std::string name = "x";  // (not "x" + ...: GCC 12 -Wrestrict false positive)
    name += std::to_string(j + 1);
    m.factor_names.push_back(name);
  }
  m.terms = calibration::model_terms(calibration::ModelKind::quadratic, k);
  m.coefficients = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.terms.size()));
  int i = 0;
  for (double v : c) m.coefficients(i++) = v;
  return m;
}

}  // namespace calibration_test
