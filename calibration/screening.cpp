#include "calibration/screening.hpp"

#include "calibration/regression.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calibration {

const EffectStats& ScreeningResult::factor(const std::string& name) const {
  for (const auto& f : factors)
    if (f.name == name) return f;
  for (const auto& f : dummies)
    if (f.name == name) return f;
  throw std::out_of_range("screening has no column '" + name + "'");
}

ScreeningResult screen_two_level(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                 const std::vector<std::string>& names,
                                 const std::vector<std::string>& dummy_names, double alpha) {
  if (x.rows() != y.size())
    throw std::invalid_argument("screening: response and design differ in rows");
  if (static_cast<Eigen::Index>(names.size()) != x.cols())
    throw std::invalid_argument("screening: names and design columns differ");
  if (!x.allFinite() || !y.allFinite())
    throw std::invalid_argument("screening: non-finite values in the data");
  if (dummy_names.empty())
    throw std::invalid_argument("screening: at least one dummy column is needed for the error");
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("screening: alpha not in (0,1)");
  for (const auto& d : dummy_names)
    if (std::find(names.begin(), names.end(), d) == names.end())
      throw std::invalid_argument("screening: dummy column '" + d + "' is not in the data");
  if (dummy_names.size() == names.size())
    throw std::invalid_argument("screening: every column is a dummy; nothing to screen");

  ScreeningResult r;
  r.alpha = alpha;
  r.mean = y.mean();
  std::vector<EffectStats> all;
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const double lo = x.col(j).minCoeff(), hi = x.col(j).maxCoeff();
    double s_lo = 0.0, s_hi = 0.0;
    int n_lo = 0, n_hi = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      if (x(i, j) == lo) {
        s_lo += y(i);
        ++n_lo;
      } else if (x(i, j) == hi) {
        s_hi += y(i);
        ++n_hi;
      } else {
        throw std::invalid_argument("screening: column '" + names[static_cast<std::size_t>(j)] +
                                    "' has more than two levels");
      }
    }
    if (n_lo == 0 || n_hi == 0)
      throw std::invalid_argument("screening: column '" + names[static_cast<std::size_t>(j)] +
                                  "' has a single level");
    EffectStats e;
    e.name = names[static_cast<std::size_t>(j)];
    e.dummy = std::find(dummy_names.begin(), dummy_names.end(), e.name) != dummy_names.end();
    e.effect = s_hi / n_hi - s_lo / n_lo;
    e.coefficient = 0.5 * e.effect;
    all.push_back(e);
  }
  double ss = 0.0;
  for (const auto& e : all)
    if (e.dummy) {
      ss += e.effect * e.effect;
      ++r.df;
    }
  r.effect_std_error = std::sqrt(ss / r.df);
  for (auto& e : all) {
    if (r.effect_std_error > 0.0) {
      e.t = e.effect / r.effect_std_error;
      e.p = t_two_sided_p(e.t, r.df);
    } else {
      e.t = e.effect == 0.0 ? 0.0 : std::copysign(INFINITY, e.effect);
      e.p = e.effect == 0.0 ? 1.0 : 0.0;
    }
    e.significant = !e.dummy && e.p < alpha;
    (e.dummy ? r.dummies : r.factors).push_back(e);
  }
  return r;
}

}  // namespace calibration
