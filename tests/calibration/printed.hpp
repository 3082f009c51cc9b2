#pragma once
// Helpers for comparing computed numbers with numbers printed in the paper.
#include <cmath>
#include <filesystem>
#include <string>

namespace calib_test {

// Number of digits after the decimal point in a printed number ("0.2562" -> 4, "65.37" -> 2).
inline int printed_decimals(const std::string& s) {
  const auto dot = s.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
}

// True if `value` rounds (half away from zero) to the printed number: |value - printed| is at
// most half a unit of the last printed digit.
inline bool rounds_to(double value, const std::string& printed) {
  const double p = std::stod(printed);
  const double half_unit = 0.5 * std::pow(10.0, -printed_decimals(printed));
  return std::abs(value - p) <= half_unit * (1.0 + 1e-9) + 1e-12;
}

inline std::filesystem::path paper_file(const std::string& name) {
  return std::filesystem::path(TRENCH_SOURCE_DIR) / "cases" / "paper" / name;
}

}  // namespace calib_test
