#pragma once
// What the residual files share (split of residuals.cpp, issue #22): residuals.cpp (alignment,
// fit statistics), residual_noise.cpp (the noise estimates) and residual_locate.cpp (locating the
// significant regions). Not part of the interface (diagnosis/residuals.hpp).
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace diagnosis::residual_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kRhoMax = 0.98;

[[noreturn]] inline void bad(const std::string& what) { throw std::invalid_argument(what); }

// Sum variances under AR(1) with unit marginal variance:
// v(m) = Var(sum of m consecutive) = v(m-1) + 1 + 2 rho (1 - rho^(m-1)) / (1 - rho).
// (residual_noise.cpp)
std::vector<double> sum_variances(std::size_t n, double rho);

}  // namespace diagnosis::residual_detail
