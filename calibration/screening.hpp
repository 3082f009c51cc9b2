#pragma once
// Main effects of a two-level screening design (Plackett–Burman, 2^k) with the error estimated
// from the effects of dummy (unassigned) columns: SE_effect = sqrt(mean of dummy effects^2),
// t = effect / SE_effect with df = number of dummy columns.
#include <Eigen/Core>

#include <string>
#include <vector>

namespace calibration {

struct EffectStats {
  std::string name;
  bool dummy = false;
  double effect = 0.0;       // mean(y | +1) - mean(y | -1)
  double coefficient = 0.0;  // effect / 2, the first-order coefficient in coded units
  double t = 0.0;
  double p = 0.0;            // two-sided
  bool significant = false;  // p < alpha (never set for dummies)
};

struct ScreeningResult {
  std::vector<EffectStats> factors;
  std::vector<EffectStats> dummies;
  double mean = 0.0;          // grand mean of the response
  double effect_std_error = 0.0;
  int df = 0;
  double alpha = 0.05;

  const EffectStats& factor(const std::string& name) const;  // throws std::out_of_range
};

// Each column of `x` must take exactly two distinct values (any units; the lower one is -1).
// `names` label the columns; `dummy_names` must be a non-empty subset of them. Throws
// std::invalid_argument on malformed input.
ScreeningResult screen_two_level(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                                 const std::vector<std::string>& names,
                                 const std::vector<std::string>& dummy_names, double alpha = 0.05);

}  // namespace calibration
