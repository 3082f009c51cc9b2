// bond_spread: a spread of bond strength (natural soil is not uniformly cemented).
//
// WITH BONDS: every active bond's strengths are redrawn as
//   sigma_max = sigma_max(pair) (1 + spread (2 u - 1)),  tau_max = tau_max(pair) (1 + spread (2 u - 1))
// (the same u for both, as dem/bonds.hpp's strength factor), sigma_max(pair), tau_max(pair) the
// current interaction-table strengths of the bond's two materials, u in [0, 1) drawn from
// std::mt19937_64(seed) once per bond in the BondModel's order (sorted by particle ids), 53-bit
// uniforms. The draw replaces the base's own strength spread; stiffnesses stay.
//
// WITHOUT BONDS (the default trench case): the spread acts on the cohesion instead. Every soil
// particle gets one of K = 8 equally likely classes, k = floor(8 u), u drawn from
// std::mt19937_64(seed) once per particle in increasing id order, and class k a region material
// (diagnosis/effects.hpp, REGIONS) whose JKR surface energy is x f_k, f_k = 1 + spread
// (2 (k + 1/2)/K - 1) (the class midpoints of the same uniform spread); a pair of classes j, k
// gets sqrt(f_j f_k). Soil-wall and soil-tool rows unchanged.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <unordered_map>

#include "dem/bonds.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/effects_support.hpp"

namespace diagnosis {

namespace {
constexpr int kClasses = 8;
}

EffectDef bond_spread_effect() {
  EffectDef d;
  d.name = "bond_spread";
  d.description = "a spread of bond strength (without bonds: of the JKR surface energy)";
  d.changes =
      "with bonds: every active bond's sigma_max, tau_max redrawn as table value x (1 + spread (2u - 1)); without "
      "bonds: particles in 8 random classes with surface energy x class factor";
  d.order = 1;
  d.params = {
      {"spread", "-", 0.5, 0.0, 0.9, false, "half-width of the uniform strength factor, as a fraction"},
      {"seed", "-", 1.0, 0.0, 2147483647.0, true, "seed of the draws (std::mt19937_64)"},
  };
  d.apply = [](const EffectValues& v, TrenchSetup& s) {
    const double spread = v.at("spread");
    std::mt19937_64 rng(static_cast<std::uint64_t>(v.at("seed")));
    EffectReport rep;
    const dem::ParticleStore& P = s.sim.particles;
    if (s.bonds && !s.bonds->bonds().empty()) {
      const dem::MaterialTable& T = s.sim.materials;
      const std::size_t n = effects::edit_bonds(s, [&](const effects::BondView& b, dem::terms::BondCoeffs& c) {
        if (!b.active || b.ia < 0 || b.ib < 0) return false;
        const double u = effects::uniform53(rng());
        const dem::BondParams& bp = T.interaction(P.material[b.ia], P.material[b.ib]).bond;
        const double f = 1 + spread * (2 * u - 1);
        c.sigma_max = bp.normal_strength * f;
        c.tau_max = bp.shear_strength * f;
        return true;
      });
      rep.add("bonds_redrawn", static_cast<double>(n));
      return rep;
    }
    std::vector<std::size_t> by_id;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (effects::is_soil_material(s, P.material[i])) by_id.push_back(i);
    std::sort(by_id.begin(), by_id.end(), [&](std::size_t a, std::size_t b) { return P.id[a] < P.id[b]; });
    std::vector<int> cls(P.size(), -1);
    for (std::size_t i : by_id) cls[i] = std::min(kClasses - 1, static_cast<int>(kClasses * effects::uniform53(rng())));
    std::vector<effects::ParamScale> scales(kClasses);
    for (int k = 0; k < kClasses; ++k) scales[k].surface_energy = 1 + spread * (2 * (k + 0.5) / kClasses - 1);
    const auto r = effects::reclass_particles(s, "bond_spread", cls, scales, &rep);
    rep.add("particles", static_cast<double>(r.particles));
    rep.add("materials_added", static_cast<double>(r.materials_added));
    rep.notes.push_back("no bonds: the spread acts on the JKR surface energy (8 classes)");
    return rep;
  };
  d.candidate.describe = "a spread of bond strength";
  d.candidate.magnitude = "spread";
  d.candidate.none = 0;
  d.candidate.probe = 0.5;
  d.candidate.rank = 6;
  d.candidate.adapt = [](const Recording&, const CandidateOptions& opt, CandidateSpec& c) {
    c.fixed = {{"seed", 1.0}};
    if (!opt.bonds)
      c.place = [](const Located&, std::map<std::string, double>&, double&) {
        return std::string("the base case forms no bonds, so a spread of their strength has nothing to act on");
      };
  };
  return d;
}

}  // namespace diagnosis
