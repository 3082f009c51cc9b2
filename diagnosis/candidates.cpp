#include "diagnosis/candidates.hpp"

#include <algorithm>

#include "diagnosis/effects.hpp"

namespace diagnosis {

std::vector<CandidateSpec> default_candidates(const Recording& rec, const CandidateOptions& opt,
                                              std::vector<std::string>* skipped) {
  auto want = [&](const std::string& n) {
    return opt.only.empty() || std::find(opt.only.begin(), opt.only.end(), n) != opt.only.end();
  };
  std::vector<const EffectDef*> defs;
  for (const EffectDef& d : effect_registry()) {
    if (!want(d.name)) continue;
    if (d.candidate.magnitude.empty() || !find_param(d, d.candidate.magnitude)) {
      if (skipped) skipped->push_back(d.name);
      continue;
    }
    defs.push_back(&d);
  }
  std::stable_sort(defs.begin(), defs.end(),
                   [](const EffectDef* u, const EffectDef* v) { return u->candidate.rank < v->candidate.rank; });
  std::vector<CandidateSpec> out;
  for (const EffectDef* d : defs) {
    const CandidateDef& cd = d->candidate;
    const EffectParam* p = find_param(*d, cd.magnitude);
    CandidateSpec c;
    c.effect = d->name;
    c.describe = cd.describe;
    c.magnitude = cd.magnitude;
    c.unit = p->unit;
    c.none = cd.none;
    c.probe = cd.probe;
    c.lower = p->lo;
    c.upper = p->hi;
    if (cd.adapt) cd.adapt(rec, opt, c);
    c.probe = std::clamp(c.probe, c.lower, c.upper);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace diagnosis
