#include "calibration/refinement.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace calibration {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Weighted sums of one layer's steps: weights 1 / se^2 when every se is known, else 1.
struct Moments {
  bool known = true;
  double sw = 0, mx = 0, my = 0, sxx = 0, sxy = 0;
};

Moments moments_of(const std::vector<RefinePoint>& path) {
  Moments m;
  for (const auto& p : path) m.known = m.known && p.se > 0;
  auto w_of = [&](const RefinePoint& p) { return m.known ? 1 / (p.se * p.se) : 1.0; };
  for (const auto& p : path) {
    const double w = w_of(p);
    m.sw += w, m.mx += w * p.model_target, m.my += w * p.mean;
  }
  m.mx /= m.sw, m.my /= m.sw;
  for (const auto& p : path) {
    const double w = w_of(p);
    m.sxx += w * (p.model_target - m.mx) * (p.model_target - m.mx), m.sxy += w * (p.model_target - m.mx) * (p.mean - m.my);
  }
  return m;
}

// "" when slope b (standard error se, 0: exact) may be used; else why not.
std::string slope_refusal(double b, double se) {
  if (!(b >= 0.2 && b <= 5)) return "the line's slope " + num(b) + " is outside [0.2, 5]";
  if (se > 0.25 * b) return "the line's slope " + num(b) + " +- " + num(se) + " is not known to 25 %";
  return "";
}

}  // namespace

RefineStep next_model_target(const std::vector<RefinePoint>& path, double target) {
  if (path.empty()) throw std::invalid_argument("next_model_target: no step measured yet");
  RefineStep r;
  const auto& last = path.back();
  r.model_target = last.model_target + (target - last.mean);   // the bias correction
  r.rule = "bias correction";
  if (path.size() < 2) return r;
  const Moments m = moments_of(path);
  if (!(m.sxx > 0)) return r;
  const double b = m.sxy / m.sxx;
  r.slope = b;
  r.slope_se = m.known ? std::sqrt(1 / m.sxx) : 0.0;
  const std::string why = slope_refusal(b, r.slope_se);
  if (!why.empty()) {
    r.rule = "bias correction (" + why + ")";
    return r;
  }
  r.model_target = m.mx + (target - m.my) / b;
  r.rule = "line through " + std::to_string(path.size()) + " steps (DEM = " + num(m.my) + " + " + num(b) + " (fit - " + num(m.mx) +
           "), slope +- " + num(r.slope_se) + ")";
  return r;
}

std::vector<RefineStep> pooled_model_targets(const std::vector<std::vector<RefinePoint>>& paths, const std::vector<double>& targets) {
  if (paths.size() != targets.size()) throw std::invalid_argument("pooled_model_targets: one target per path expected");
  std::vector<Moments> m;
  for (const auto& p : paths) {
    if (p.empty()) throw std::invalid_argument("pooled_model_targets: a layer with no step measured");
    m.push_back(moments_of(p));
  }
  // the common slope: every layer centred on its own weighted mean
  bool all_known = true;
  double sxx = 0, sxy = 0;
  int spread = 0;
  for (const auto& q : m) {
    all_known = all_known && q.known;
    sxx += q.sxx, sxy += q.sxy;
    if (q.sxx > 0) ++spread;
  }
  const bool common_ok = spread > 0 && sxx > 0;
  const double bc = common_ok ? sxy / sxx : 1.0, bc_se = common_ok && all_known ? std::sqrt(1 / sxx) : 0.0;
  const std::string common_why = common_ok ? slope_refusal(bc, bc_se) : std::string("no layer's steps spread in the fit's target");

  std::vector<RefineStep> out;
  for (std::size_t t = 0; t < paths.size(); ++t) {
    const Moments& q = m[t];
    const std::string n = std::to_string(paths[t].size()) + " step" + (paths[t].size() > 1 ? "s" : "");
    const std::string through = " through the weighted mean of its " + n + " (fit " + num(q.mx) + ", DEM " + num(q.my) + ")";
    RefineStep r;
    std::string own_why = "its steps do not spread in the fit's target";
    if (q.sxx > 0) {
      const double b = q.sxy / q.sxx, se = q.known ? std::sqrt(1 / q.sxx) : 0.0;
      own_why = slope_refusal(b, se);
      if (own_why.empty()) {
        r.slope = b, r.slope_se = se;
        r.model_target = q.mx + (targets[t] - q.my) / b;
        r.rule = "pooled: the line of this layer's " + n + ", slope " + num(b) + " +- " + num(se) + "," + through;
        out.push_back(r);
        continue;
      }
    }
    if (common_why.empty()) {
      r.slope = bc, r.slope_se = bc_se;
      r.model_target = q.mx + (targets[t] - q.my) / bc;
      r.rule = "pooled: the slope common to the " + std::to_string(spread) + " layers with spread, " + num(bc) + " +- " + num(bc_se) + " (this layer's own: " +
               own_why + ")," + through;
    } else {
      r.slope = 1, r.slope_se = 0;
      r.model_target = q.mx + (targets[t] - q.my);
      r.rule = "pooled bias correction (this layer's own slope: " + own_why + "; the common one: " + common_why + ")," + through;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace calibration
