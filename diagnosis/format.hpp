#pragma once
// A number as the diagnosis writes it in its verdicts and reports: `prec` significant digits
// (common/text.hpp).
#include "common/text.hpp"

namespace diagnosis {

using trench::text::fmt;

}  // namespace diagnosis
