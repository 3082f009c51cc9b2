#pragma once
// Small helpers shared by the calibration pipeline's files (not part of its interface).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "calibration/pipeline/calibrate.hpp"
#include "common/text.hpp"

namespace trench::calibration_pipeline::detail {

// A number with 10 significant digits, as the calibration reports print them.
inline std::string fmt10(double v) { return trench::text::fmt(v, 10); }

// {key: natural value} of the plan's factors, in their order.
inline nlohmann::ordered_json settings_json(const CalibrationPlan& plan, const std::vector<double>& v) {
  nlohmann::ordered_json nat;
  for (std::size_t j = 0; j < plan.factors.size(); ++j) nat[plan.factors[j].key] = v.at(j);
  return nat;
}

// "key = value, ..." of a settings object, for the report's tables.
inline std::string settings_text(const nlohmann::ordered_json& settings) {
  std::string st;
  for (const auto& [key, val] : settings.items()) st += (st.empty() ? "" : ", ") + key + " = " + fmt10(val.get<double>());
  return st;
}

// calibration.json's "factors": name, key, low and high of each, in plan order.
inline nlohmann::ordered_json factors_json(const CalibrationPlan& plan) {
  nlohmann::ordered_json fj = nlohmann::ordered_json::array();
  for (const auto& f : plan.factors) fj.push_back({{"name", f.name}, {"key", f.key}, {"low", f.low}, {"high", f.high}});
  return fj;
}

// calibration.json's "layer_parameters" (the file and each layer's fixed values); null without one.
inline nlohmann::ordered_json layer_parameters_json(const CalibrationPlan& plan) {
  if (plan.layer_parameters.empty()) return nullptr;
  nlohmann::ordered_json lf;
  for (const auto& [ln, kv] : plan.layer_fixed)
    for (const auto& [key, v] : kv) lf[ln][key] = v;
  return {{"file", plan.layer_parameters}, {"values", lf}};
}

// Response m of a result: its `responses` when filled (the lab runs fill them), else `response`
// (m = 0). Throws std::runtime_error naming the run when an envelope result lacks one.
inline double response_of(const PointResult& r, std::size_t m) {
  if (r.responses.empty() && m == 0) return r.response;
  if (m >= r.responses.size()) throw std::runtime_error("calibrate: run " + r.run_dir + " has no response " + std::to_string(m + 1));
  return r.responses[m];
}

inline std::vector<double> natural_of(const CalibrationPlan& plan, const Eigen::VectorXd& coded) {
  std::vector<double> v;
  for (std::size_t j = 0; j < plan.factors.size(); ++j)
    v.push_back(plan.factors[j].centre() + coded[static_cast<Eigen::Index>(j)] * plan.factors[j].half_range());
  return v;
}

}  // namespace trench::calibration_pipeline::detail
