#pragma once
// Small helpers shared by the validation's files (plan.cpp, assemble.cpp, report.cpp); not part of
// its interface (validation/validate.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "validation/validate.hpp"
#include "common/text.hpp"

namespace trench::validation::detail {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

inline json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
inline double dnum(const json& j, double def = std::nan("")) { return j.is_number() ? j.get<double>() : def; }

inline std::string pct(double e) {
  if (!std::isfinite(e)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f %%", 100 * e);
  return b;
}
// n/a for a number not measured (NaN) or infinite
// A printf conversion of v, or "n/a" where v is not finite (a quantity a run did not produce).
inline std::string fmt_or_na(const char* f, double v) { return std::isfinite(v) ? trench::text::fmt(f, v) : "n/a"; }

// The mean and the sample standard deviation of `x` (sd NaN below two values, mean NaN when empty;
// a NaN in x makes both NaN).
struct MeanSd {
  double mean = std::nan(""), sd = std::nan("");
};
inline MeanSd mean_sd(const std::vector<double>& x) {
  MeanSd r;
  if (x.empty()) return r;
  const double n = static_cast<double>(x.size());
  r.mean = 0;
  for (double xi : x) r.mean += xi / n;
  if (x.size() > 1) {
    double ss = 0;
    for (double xi : x) ss += (xi - r.mean) * (xi - r.mean);
    r.sd = std::sqrt(ss / (n - 1));
  }
  return r;
}

// The median over a trench run's stations of the surface on the centre line above the original
// surface (NaN when the summary has none: runs made before it was written).
inline double median_centre_height_mm(const json& run) {
  std::vector<double> h;
  for (const auto& st : run.value("stations", json::array()))
    if (const double x = dnum(st.value("centre_height_mm", json())); std::isfinite(x)) h.push_back(x);
  if (h.empty()) return std::nan("");
  std::sort(h.begin(), h.end());
  const std::size_t n = h.size();
  return n % 2 ? h[n / 2] : 0.5 * (h[n / 2 - 1] + h[n / 2]);
}

// What the convergence table and the bins' table show of one trench run's summary.
inline ojson trench_row(const json& s) {
  return {{"particles", s.value("particles", json())},
          {"bonds", s.value("bonds", json::object()).value("formed", json())},
          {"draft_force_N", s.value("draft_force_N", json())},
          {"draft_force_std_N", s.value("draft_force_std_N", json())},
          {"trench_width_mm", s.value("trench_width_mm", json())},
          {"ridge_height_mm", s.value("ridge_height_mm", json())},
          {"valid_stations", s.value("valid_stations", json())},
          {"centre_height_median_mm", num(median_centre_height_mm(s))},
          {"wall_seconds", s.value("wall_seconds", json())}};
}

// "lo–hi N (±x % of the field value)" over the bins' drafts.
inline std::string bins_span(const ojson& bins, double field) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& b : bins)
    if (b["draft_force_N"].is_number()) {
      lo = std::min(lo, b["draft_force_N"].get<double>());
      hi = std::max(hi, b["draft_force_N"].get<double>());
    }
  if (!(lo <= hi)) return "n/a";
  return fmt_or_na("%.0f", lo) + "–" + fmt_or_na("%.0f N", hi) + " (" + pct((hi - lo) / field) + " of the field value)";
}

// The trench case as parsed, its includes expanded (what every trench run of the plan starts
// from); plan.cpp.
toml::table expanded_trench(const ValidationPlan& plan);
// soil_bin.seed of a trench case table (the soil bin's default, 1, when it has none); plan.cpp.
long long soil_bin_seed(const toml::table& t);

}  // namespace trench::validation::detail
