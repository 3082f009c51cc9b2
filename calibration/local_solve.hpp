#pragma once
// Internal to calibration/ (inverse.cpp, envelope_solve.cpp): one local NLopt solve whose
// result is kept whatever the stop. NLopt throws when it stops on round-off or a generic failure;
// x then still holds the best point it found, which the multistart solves compare with the others.
#include <nlopt.hpp>

#include <stdexcept>
#include <vector>

namespace calibration::detail {

inline void run_local(nlopt::opt& opt, std::vector<double>& x) {
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {   // x holds the best point found
  } catch (const std::runtime_error&) {         // generic failure; x still usable
  }
}

}  // namespace calibration::detail
