#pragma once
// A number as the diagnosis writes it in its verdicts and reports: `prec` significant digits.
#include <iomanip>
#include <sstream>
#include <string>

namespace diagnosis {

inline std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os << std::setprecision(prec) << v;
  return os.str();
}

}  // namespace diagnosis
