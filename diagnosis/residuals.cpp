// Residuals (issue #7): the alignment of a simulated run onto a recording's samples and the fit
// statistics. The noise estimates are in residual_noise.cpp, the location of the significant
// regions in residual_locate.cpp (split of this file, issue #22).
#include "diagnosis/residuals.hpp"

#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "diagnosis/residuals_detail.hpp"

namespace diagnosis {

using namespace residual_detail;

LinearInterp::LinearInterp(std::span<const double> xs, std::span<const double> ys, Ends ends) : ends_(ends) {
  for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i)
    if (std::isfinite(ys[i])) {
      x_.push_back(xs[i]);
      y_.push_back(ys[i]);
    }
}

double LinearInterp::operator()(double q) const {
  if (x_.empty() || !std::isfinite(q)) return kNaN;
  if (q < x_.front() || q > x_.back()) {
    if (ends_ == Ends::nan) return kNaN;
    return q < x_.front() ? y_.front() : y_.back();
  }
  const auto it = std::lower_bound(x_.begin(), x_.end(), q);
  const std::size_t j = static_cast<std::size_t>(it - x_.begin());
  if (x_[j] == q) return y_[j];
  const double w = (q - x_[j - 1]) / (x_[j] - x_[j - 1]);
  return y_[j - 1] + w * (y_[j] - y_[j - 1]);
}

// ------------------------------------------------------------------------------- alignment

AlignedForce align_force(const Recording& rec, const ForceTrace& sim) {
  const std::size_t n = sim.x.size();
  if (sim.fx.size() != n || sim.fz.size() != n) bad("align_force: simulated x, fx, fz differ in length");
  if (n < 2) bad("align_force: the simulated trace needs at least 2 samples");
  // collapse runs of equal x into their mean
  std::vector<double> xs, fx, fz;
  for (std::size_t i = 0; i < n;) {
    if (!std::isfinite(sim.x[i]) || !std::isfinite(sim.fx[i]) || !std::isfinite(sim.fz[i]))
      bad("align_force: simulated sample " + std::to_string(i) + " is not finite");
    if (i > 0 && sim.x[i] < sim.x[i - 1])
      bad("align_force: simulated x decreases at sample " + std::to_string(i));
    std::size_t j = i;
    double sx = 0, sz = 0;
    while (j < n && sim.x[j] == sim.x[i]) {
      if (!std::isfinite(sim.fx[j]) || !std::isfinite(sim.fz[j]))
        bad("align_force: simulated sample " + std::to_string(j) + " is not finite");
      sx += sim.fx[j];
      sz += sim.fz[j];
      ++j;
    }
    xs.push_back(sim.x[i]);
    fx.push_back(sx / static_cast<double>(j - i));
    fz.push_back(sz / static_cast<double>(j - i));
    i = j;
  }
  const LinearInterp ix(xs, fx), iz(xs, fz);
  const Conditions& c = rec.conditions;
  const ForceSeries& f = rec.force;
  AlignedForce a;
  bool first = true;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.x[i] < c.zone_x0 || f.x[i] > c.zone_x1) continue;
    if (first) a.first_index = i;
    first = false;
    const double sfx = ix(f.x[i]), sfz = iz(f.x[i]);
    if (!std::isfinite(sfx) || !std::isfinite(sfz))
      bad("align_force: the simulated trace covers x in [" + std::to_string(xs.front()) + ", " +
          std::to_string(xs.back()) + "] m but recorded sample " + std::to_string(i) +
          " lies at x = " + std::to_string(f.x[i]) + " m in the data zone");
    a.x.push_back(f.x[i]);
    a.fx_rec.push_back(f.fx[i]);
    a.fz_rec.push_back(f.fz[i]);
    a.fx_sim.push_back(sfx);
    a.fz_sim.push_back(sfz);
  }
  return a;
}

std::vector<AlignedProfile> align_profiles(const Recording& rec,
                                           const std::vector<StationProfile>& sim,
                                           double tol) {
  std::vector<AlignedProfile> out;
  for (const StationProfile& p : rec.profiles) {
    const StationProfile* s = nullptr;
    for (const StationProfile& q : sim)
      if (std::abs(q.station_x - p.station_x) <= tol) s = &q;
    if (!s)
      bad("align_profiles: no simulated profile at station x = " + std::to_string(p.station_x) + " m");
    if (s->y.size() != s->z.size()) bad("align_profiles: simulated y and z differ in length");
    for (std::size_t j = 0; j < s->y.size(); ++j) {
      if (!std::isfinite(s->y[j])) bad("align_profiles: simulated y is not finite");
      if (j > 0 && !(s->y[j] > s->y[j - 1]))
        bad("align_profiles: simulated y must increase (station x = " + std::to_string(p.station_x) + " m)");
    }
    const LinearInterp iz(s->y, s->z);
    AlignedProfile a;
    a.station_x = p.station_x;
    a.y = p.y;
    a.z_rec = p.z;
    for (double y : p.y) a.z_sim.push_back(iz(y));
    out.push_back(std::move(a));
  }
  return out;
}

MeanProfileResidual mean_profile_residual(const std::vector<AlignedProfile>& profiles) {
  MeanProfileResidual m;
  if (profiles.empty()) return m;
  const std::vector<double>& grid = profiles.front().y;
  std::vector<LinearInterp> res, zr, zs;
  for (const AlignedProfile& p : profiles) {
    std::vector<double> r(p.y.size());
    for (std::size_t j = 0; j < p.y.size(); ++j) r[j] = p.z_rec[j] - p.z_sim[j];   // NaN stays NaN
    res.emplace_back(p.y, r);
    zr.emplace_back(p.y, p.z_rec);
    zs.emplace_back(p.y, p.z_sim);
  }
  for (double y : grid) {
    double sr = 0, szr = 0, szs = 0;
    int k = 0;
    for (std::size_t s = 0; s < profiles.size(); ++s) {
      const double r = res[s](y);
      if (!std::isfinite(r)) continue;
      sr += r;
      szr += zr[s](y);
      szs += zs[s](y);
      ++k;
    }
    if (k == 0) continue;
    m.y.push_back(y);
    m.residual.push_back(sr / k);
    m.z_rec.push_back(szr / k);
    m.z_sim.push_back(szs / k);
    m.stations.push_back(k);
  }
  return m;
}

// ------------------------------------------------------------------------------- fit

double rms(std::span<const double> v) {
  double s = 0;
  std::size_t k = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x * x;
      ++k;
    }
  return k ? std::sqrt(s / static_cast<double>(k)) : kNaN;
}

FitStatistics fit_statistics(const AlignedForce& f, const std::vector<AlignedProfile>& profiles) {
  FitStatistics st;
  std::vector<double> rx(f.size()), rz(f.size()), rp;
  for (std::size_t i = 0; i < f.size(); ++i) {
    rx[i] = f.fx_rec[i] - f.fx_sim[i];
    rz[i] = f.fz_rec[i] - f.fz_sim[i];
  }
  for (const AlignedProfile& p : profiles)
    for (std::size_t j = 0; j < p.y.size(); ++j)
      if (std::isfinite(p.z_sim[j])) rp.push_back(p.z_rec[j] - p.z_sim[j]);
  st.n_force = f.size();
  st.rms_fx = rms(rx);
  st.rms_fz = rms(rz);
  st.n_profile = rp.size();
  st.rms_profile = rms(rp);
  return st;
}

NestedFTest nested_f_test(double rss_base, double rss_ext, int p_base, int p_ext, double n_eff) {
  if (!(p_base >= 0 && p_base < p_ext && static_cast<double>(p_ext) < n_eff))
    bad("nested_f_test: expected 0 <= params_base < params_extended < n_eff");
  if (!(rss_ext > 0) || !(rss_base >= 0) || !std::isfinite(rss_base) || !std::isfinite(rss_ext))
    bad("nested_f_test: expected rss_extended > 0 and rss_base >= 0, finite");
  NestedFTest t;
  t.df1 = p_ext - p_base;
  t.df2 = n_eff - p_ext;
  t.f = std::max(0.0, (rss_base - rss_ext) / t.df1) / (rss_ext / t.df2);
  boost::math::fisher_f_distribution<double> F(t.df1, t.df2);
  t.p_value = t.f > 0 ? boost::math::cdf(boost::math::complement(F, t.f)) : 1.0;
  return t;
}

FitHeldOutSplit split_fit_heldout(const Recording& rec, int blocks) {
  if (blocks < 2) bad("split_fit_heldout: travel_blocks must be >= 2");
  FitHeldOutSplit s;
  const Conditions& c = rec.conditions;
  for (std::size_t i = 0; i < c.stations.size(); ++i)
    (i % 2 == 0 ? s.fit_stations : s.held_stations).push_back(c.stations[i]);
  const double len = (c.zone_x1 - c.zone_x0) / blocks;
  for (int b = 0; b < blocks; ++b) {
    const double from = c.zone_x0 + b * len;
    const double to = b + 1 == blocks ? c.zone_x1 : c.zone_x0 + (b + 1) * len;
    (b % 2 == 0 ? s.fit_travel : s.held_travel).push_back({from, to});
  }
  for (std::size_t i = 0; i < rec.force.size(); ++i) {
    const double x = rec.force.x[i];
    if (x < c.zone_x0 || x > c.zone_x1) continue;
    int b = static_cast<int>(std::floor((x - c.zone_x0) / len));
    b = std::clamp(b, 0, blocks - 1);
    // floating-point guard: the boundary belongs to the block after it
    while (b + 1 < blocks && x >= c.zone_x0 + (b + 1) * len) ++b;
    while (b > 0 && x < c.zone_x0 + b * len) --b;
    (b % 2 == 0 ? s.fit_samples : s.held_samples).push_back(i);
  }
  return s;
}

}  // namespace diagnosis
