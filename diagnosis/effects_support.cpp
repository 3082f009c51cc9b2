#include "diagnosis/effects_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <utility>

#include "dem/bonds.hpp"
#include "dem/timestep.hpp"

namespace diagnosis::effects {

bool ParamScale::identity() const {
  return surface_energy == 1 && static_friction == 1 && rolling_friction == 1 && bond_strength == 1 &&
         bond_stiffness == 1;
}

ParamScale mix_scales(const ParamScale& a, const ParamScale& b) {
  // the rule of dem::mix_interactions (dem/soil_bin.hpp) applied to the factors
  ParamScale m;
  m.surface_energy = std::sqrt(a.surface_energy * b.surface_energy);
  m.static_friction = 0.5 * (a.static_friction + b.static_friction);
  m.rolling_friction = 0.5 * (a.rolling_friction + b.rolling_friction);
  m.bond_strength = std::min(a.bond_strength, b.bond_strength);
  m.bond_stiffness = std::sqrt(a.bond_stiffness * b.bond_stiffness);
  return m;
}

dem::InteractionParams scaled(dem::InteractionParams p, const ParamScale& s) {
  p.surface_energy *= s.surface_energy;
  p.static_friction *= s.static_friction;
  p.rolling_friction *= s.rolling_friction;
  p.bond.normal_strength *= s.bond_strength;
  p.bond.shear_strength *= s.bond_strength;
  p.bond.normal_stiffness *= s.bond_stiffness;
  p.bond.shear_stiffness *= s.bond_stiffness;
  return p;
}

bool is_soil_material(const TrenchSetup& s, int m) { return m != s.steel && m != s.tool_material; }

int add_material_copy(dem::MaterialTable& t, int src, const std::string& name) {
  dem::Material m = t.material(src);
  std::string n = name;
  for (int k = 2; t.find(n) >= 0; ++k) n = name + "#" + std::to_string(k);
  m.name = n;
  return t.add_material(m);
}

ReclassResult reclass_particles(TrenchSetup& s, const std::string& tag, const std::vector<int>& cls,
                                std::vector<ParamScale> scales, EffectReport* report) {
  if (!s.bonds)
    for (auto& f : scales) f.bond_strength = f.bond_stiffness = 1;   // no bonds: the table's bond constants stay
  dem::Simulation& sim = s.sim;
  dem::MaterialTable& T = sim.materials;
  dem::ParticleStore& P = sim.particles;
  if (cls.size() != P.size()) throw EffectError(tag + ": internal: one class per particle expected");
  ReclassResult r;
  const int n0 = T.size();
  // one new material per (current material, class), in sorted order (deterministic)
  std::map<std::pair<int, int>, int> fresh;
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (cls[i] < 0) continue;
    if (cls[i] >= static_cast<int>(scales.size())) throw EffectError(tag + ": internal: class out of range");
    if (!is_soil_material(s, P.material[i]))
      throw EffectError(tag + ": particle " + std::to_string(P.id[i]) + " has the walls' or the tool's material");
    fresh.emplace(std::pair{P.material[i], cls[i]}, -1);
  }
  if (fresh.empty()) return r;
  std::vector<int> orig(n0);
  std::vector<ParamScale> sc(n0);
  for (int m = 0; m < n0; ++m) orig[m] = m;
  for (auto& [key, idx] : fresh) {
    std::string name = T.material(key.first).name + "/" + tag;
    if (scales.size() > 1) name += "#" + std::to_string(key.second);
    idx = add_material_copy(T, key.first, name);
    orig.push_back(key.first);
    sc.push_back(scales[key.second]);
  }
  const int n1 = T.size();
  r.materials_added = static_cast<std::size_t>(n1 - n0);
  for (int a = n0; a < n1; ++a)
    for (int b = 0; b <= a; ++b) {
      if (!T.has_interaction(orig[a], orig[b])) continue;
      dem::InteractionParams p = T.interaction(orig[a], orig[b]);
      if (is_soil_material(s, orig[b])) p = scaled(p, mix_scales(sc[a], sc[b]));   // sc[b] = 1 for an old material
      T.set_interaction(a, b, p);
    }
  for (std::size_t i = 0; i < P.size(); ++i)
    if (cls[i] >= 0) {
      P.material[i] = fresh.at({P.material[i], cls[i]});
      ++r.particles;
    }
  const ParamScale one;
  r.bonds_scaled = edit_bonds(s, [&](const BondView& v, dem::terms::BondCoeffs& c) {
    if (!v.active || v.ia < 0 || v.ib < 0) return false;
    const ParamScale& fa = cls[v.ia] >= 0 ? scales[cls[v.ia]] : one;
    const ParamScale& fb = cls[v.ib] >= 0 ? scales[cls[v.ib]] : one;
    const ParamScale f = mix_scales(fa, fb);
    if (f.bond_strength == 1 && f.bond_stiffness == 1) return false;
    c.Sn *= f.bond_stiffness;
    c.St *= f.bond_stiffness;
    c.sigma_max *= f.bond_strength;
    c.tau_max *= f.bond_strength;
    return true;
  });
  reprepare(sim, report);
  return r;
}

namespace {
// dem/bonds.cpp's state, format 2: magic "TRBONDS2" (8), version u32, seed u64, formation time
// f64, formed flag u8, formed u64, broken u64, bond count u64 = 53 bytes; then per bond: ids a, b
// (i64), R_b, S_n, S_t, sigma_max, tau_max (f64), axis, Fn, Ft, Mn, Mt (3 f64 each), sigma, tau,
// broken time (f64), status u8, max_distance f64, separated u8 = 210 bytes; then the layer-pair
// table: count u64 and 16 bytes per entry.
constexpr std::size_t kHeader = 8 + 4 + 8 + 8 + 1 + 8 + 8 + 8;
constexpr std::size_t kPerBond = 2 * 8 + 5 * 8 + 15 * 8 + 3 * 8 + 1 + 8 + 1;
template <class T>
T read_at(const std::string& s, std::size_t off) {
  T v;
  std::memcpy(&v, s.data() + off, sizeof v);
  return v;
}
}  // namespace

std::size_t edit_bonds(TrenchSetup& s, const std::function<bool(const BondView&, dem::terms::BondCoeffs&)>& edit) {
  if (!s.bonds) return 0;
  const std::vector<dem::Bond>& list = s.bonds->bonds();
  if (list.empty()) return 0;
  std::string st = s.bonds->serialize();
  auto unknown = [](const std::string& why) {
    throw EffectError("bond state of a format the effects do not know (" + why +
                      "); diagnosis/effects_support.cpp follows format 2 of dem/bonds.cpp");
  };
  if (st.size() < kHeader || std::memcmp(st.data(), "TRBONDS2", 8) != 0) unknown("magic");
  if (read_at<std::uint32_t>(st, 8) != 2) unknown("version " + std::to_string(read_at<std::uint32_t>(st, 8)));
  const auto nb = read_at<std::uint64_t>(st, 45);
  if (nb != list.size()) unknown("bond count");
  const std::size_t tail = kHeader + nb * kPerBond;
  if (st.size() < tail + 8) unknown("size");
  if (st.size() != tail + 8 + 16 * read_at<std::uint64_t>(st, tail)) unknown("size");
  std::size_t n = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const dem::Bond& b = list[k];
    const std::size_t off = kHeader + k * kPerBond;
    if (read_at<dem::Id>(st, off) != b.a || read_at<dem::Id>(st, off + 8) != b.b) unknown("bond order");
    BondView v;
    v.a = b.a;
    v.b = b.b;
    v.ia = b.ia;
    v.ib = b.ib;
    v.active = b.status == dem::BondStatus::Active;
    dem::terms::BondCoeffs c = b.coeffs;
    if (!edit(v, c)) continue;
    if (!(c.Sn > 0 && c.St > 0 && c.sigma_max > 0 && c.tau_max > 0 && std::isfinite(c.Sn) && std::isfinite(c.St) &&
          std::isfinite(c.sigma_max) && std::isfinite(c.tau_max)))
      throw EffectError("an effect made a bond's stiffness or strength non-positive");
    const double vals[5] = {c.Rb, c.Sn, c.St, c.sigma_max, c.tau_max};
    std::memcpy(st.data() + off + 16, vals, sizeof vals);
    ++n;
  }
  if (n) s.bonds->deserialize(st);
  return n;
}

void reprepare(dem::Simulation& sim, EffectReport* report) {
  if (sim.particles.size() > 0 && !sim.params.force_time_step) {
    const dem::TimeStepReport ts = sim.time_step_report_at(sim.params.dt);
    if (ts.stable > 0 && sim.params.dt > sim.params.time_step_fraction * ts.stable) {
      const double dt = 0.9 * sim.params.time_step_fraction * ts.stable;
      if (report) {
        report->add("dt_before_s", sim.params.dt);
        report->add("dt_s", dt);
        report->notes.push_back("time step lowered to 0.9 x " + std::to_string(sim.params.time_step_fraction) +
                                " x the stable step, limited by " + ts.limiting);
      }
      sim.params.dt = dt;
    }
  }
  if (!sim.initialized()) return;   // initialize() will check the set-up
  dem::Simulation::State st = sim.capture();
  sim.restore(std::move(st));
}

double depth_of(const dem::Simulation& sim, std::size_t i) { return -sim.particles.x[i].z(); }

double uniform53(unsigned long long bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace diagnosis::effects
