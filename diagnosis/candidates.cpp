#include "diagnosis/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "diagnosis/effects.hpp"

namespace diagnosis {
namespace {

// The bounds of an effect's parameter from the registry.
bool bounds(const std::string& effect, const std::string& param, double& lo, double& hi, std::string& unit) {
  const EffectDef* d = find_effect(effect);
  if (!d) return false;
  const EffectParam* p = find_param(*d, param);
  if (!p) return false;
  lo = p->lo;
  hi = p->hi;
  unit = p->unit;
  return true;
}

const Region* strongest(const std::vector<Region>& rs) {
  const Region* b = nullptr;
  for (const Region& r : rs)
    if (!b || std::abs(r.z) > std::abs(b->z)) b = &r;
  return b;
}

}  // namespace

std::vector<CandidateSpec> default_candidates(const Recording& rec, const CandidateOptions& opt,
                                              std::vector<std::string>* skipped) {
  std::vector<CandidateSpec> out;
  auto want = [&](const std::string& n) {
    return opt.only.empty() || std::find(opt.only.begin(), opt.only.end(), n) != opt.only.end();
  };
  auto add = [&](CandidateSpec c) {
    if (!want(c.effect)) return;
    std::string unit;
    if (!bounds(c.effect, c.magnitude, c.lower, c.upper, unit)) {
      if (skipped) skipped->push_back(c.effect);
      return;
    }
    c.unit = unit;
    c.probe = std::clamp(c.probe, c.lower, c.upper);
    out.push_back(std::move(c));
  };

  add({"adhesion", "soil-tool adhesion (JKR surface energy of soil on steel)", "surface_energy", "", 0, 5, 0, 0, {}, {}, {}});

  {
    // the deepest layer the tool reaches
    double top = 0, bottom = opt.tool_depth;
    double prev = 0;
    for (double b : opt.layer_bottoms) {
      if (prev < opt.tool_depth) { top = prev; bottom = b; }
      prev = b;
    }
    CandidateSpec c{"hard_pan", "a hard pan (a depth band of stronger, stiffer soil)", "strength_factor", "", 1, 3, 0, 0,
                    {{"top", top}, {"bottom", bottom}, {"friction_factor", 1.0}, {"stiffness_factor", 1.0}}, {}, {}};
    add(c);
  }
  {
    const double zone = rec.conditions.zone_x1 - rec.conditions.zone_x0;
    CandidateSpec c{"patch", "an along-track patch of stronger or weaker soil", "strength_factor", "", 1, 2, 0, 0,
                    {{"depth", 2.0}, {"friction_factor", 1.0}, {"stiffness_factor", 1.0}}, {}, {}};
    c.place = [zone](const Located& L, std::map<std::string, double>& fixed, double& probe) {
      const Region* r = strongest(L.force.regions);
      if (!r) return std::string("no draft region was located for it to cover");
      if (r->to - r->from >= 0.9 * zone) return std::string("the draft differs over the whole data zone, not over a patch");
      fixed["x0"] = r->from;
      fixed["x1"] = r->to;
      probe = r->mean_residual > 0 ? 2.0 : 0.5;
      return std::string();
    };
    add(c);
  }
  add({"stratification", "the layering itself (per-layer parameters against their mean)", "contrast", "", 1, 0, 0, 0, {}, {}, {}});
  add({"rolling_resistance", "a changed rolling resistance (particle shape)", "factor", "", 1, 1.5, 0, 0, {}, {}, {}});
  {
    CandidateSpec c{"recorded_speed", "the recorded tractor speed instead of the nominal one", "speed_factor", "", 1, 1, 0, 0, {}, {}, {}};
    double mean = 0;
    int n = 0;
    if (rec.force.speed)
      for (std::size_t k = 0; k < rec.force.size(); ++k)
        if (rec.force.x[k] >= rec.conditions.zone_x0 && rec.force.x[k] <= rec.conditions.zone_x1) {
          mean += (*rec.force.speed)[k];
          ++n;
        }
    const double ratio = n > 0 ? mean / n / rec.conditions.nominal_speed : 1.0;
    c.probe = ratio;
    if (n > 0 && std::abs(ratio - 1) >= 0.01) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "the recorded speed averages %.3g x the nominal one in the data zone", ratio);
      c.evidence = buf;
    }
    c.place = [n, ratio](const Located&, std::map<std::string, double>&, double& probe) {
      if (n == 0) return std::string("the recording has no speed column");
      if (std::abs(ratio - 1) < 1e-3) return std::string("the recorded speed is the nominal one");
      probe = ratio;
      return std::string();
    };
    add(c);
  }
  {
    CandidateSpec c{"bond_spread", "a spread of bond strength", "spread", "", 0, 0.5, 0, 0, {{"seed", 1.0}}, {}, {}};
    if (!opt.bonds)
      c.place = [](const Located&, std::map<std::string, double>&, double&) {
        return std::string("the base case forms no bonds, so a spread of their strength has nothing to act on");
      };
    add(c);
  }
  return out;
}

}  // namespace diagnosis
