#include "dem/terms/registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace dem::terms {

const std::vector<TermInfo>& registry() {
  static const std::vector<TermInfo> table = {
      {"normal", "hertz", "dem/terms/normal_hertz.hpp",
       {{"youngs_modulus|shear_modulus", "Pa", "material stiffness, gives E*"}, {"poisson", "-", "Poisson's ratio"}},
       {}, {}, "Hertz 1882; EDEM Hertz-Mindlin: F = 4/3 E* sqrt(R*) delta^1.5"},
      {"cohesion", "jkr", "dem/terms/cohesion_jkr.hpp",
       {{"surface_energy", "J/m^2", "surface energy gamma (work of adhesion 2 gamma)"}},
       {"flags.bit0 (adhesive contact established)"}, {},
       "Johnson, Kendall & Roberts 1971; paper Eq. (1)-(2): f_c = 3 pi gamma R*, "
       "delta_c = (27 pi^2 R* gamma^2 / (16 E*^2))^(1/3)"},
      {"damping", "tsuji", "dem/terms/damping_tsuji.hpp",
       {{"restitution", "-", "coefficient of restitution e"}, {"damping_model", "-", "exact | edem (rule for beta)"}},
       {}, {}, "Tsuji et al. 1992; EDEM: F_d = -2 sqrt(5/6) beta sqrt(S m*) v"},
      {"tangential", "mindlin", "dem/terms/tangential_mindlin.hpp",
       {{"static_friction", "-", "Coulomb friction coefficient mu_s"}},
       {"shear (Vec3, m)"}, {}, "Mindlin 1949; EDEM: S_t = 8 G* sqrt(R* delta), |F_t| <= mu_s F_n"},
      {"rolling", "constant_torque", "dem/terms/rolling_cdt.hpp",
       {{"rolling_friction", "-", "rolling friction coefficient mu_r"}},
       {}, {"rolling:elastic_plastic"}, "Ai et al. 2011 model A; EDEM: tau = -mu_r F_n R_i w_hat"},
      {"rolling", "elastic_plastic", "dem/terms/rolling_epsd.hpp",
       {{"rolling_friction", "-", "rolling friction coefficient mu_r"},
        {"rolling_damping", "-", "viscous damping ratio eta_r"}},
       {"roll (Vec3, N m)"}, {"rolling:constant_torque"},
       "Ai et al. 2011 model C: k_r = 2.25 k_n mu_r^2 R*^2, |M| <= mu_r R* F_n"},
      {"bond", "bonding_v2", "dem/terms/bond_v2.hpp",
       {{"bond_normal_stiffness", "N/m^3", "normal stiffness per unit area S_n"},
        {"bond_shear_stiffness", "N/m^3", "shear stiffness per unit area S_t"},
        {"bond_normal_strength", "Pa", "normal (tensile) strength sigma_max"},
        {"bond_shear_strength", "Pa", "shear strength tau_max"},
        {"bond_disk_scale", "-", "R_b = bond_disk_scale x min(r_i, r_j)"},
        {"bond_contact_radius_factor", "-", "bonds form where distance <= (r_i + r_j) x factor"},
        {"bond_break_on_separation", "bool", "true (EDEM): a bond also breaks when distance > (r_i + r_j) x factor"},
        {"bond_stiffness_spread", "-", "uniform +-fraction of S_n, S_t per bond (seeded)"},
        {"bond_strength_spread", "-", "uniform +-fraction of sigma_max, tau_max per bond (seeded)"}},
       {"axis (Vec3, -)", "Fn (Vec3, N)", "Ft (Vec3, N)", "Mn (Vec3, N m)", "Mt (Vec3, N m)"}, {},
       "Potyondy & Cundall 2004 parallel bond; paper Eq. (3)-(10): dFn = -v_n S_n A dt, dFt = -v_t S_t A dt, "
       "dMn = -w_n S_t J dt, dMt = -w_t S_n J/2 dt, A = pi R_b^2, J = pi R_b^4/2; break at "
       "sigma_max < Fn/A + 2 Mt R_b/J or tau_max < Ft/A + Mn R_b/J"},
  };
  return table;
}

const TermInfo* find_term(const std::string& slot, const std::string& model) {
  for (const auto& t : registry())
    if (t.slot == slot && t.model == model) return &t;
  return nullptr;
}

std::vector<std::string> active_terms(const ContactLaw& L) {
  std::vector<std::string> out;
  out.push_back(L.jkr ? "cohesion:jkr" : "normal:hertz");
  out.push_back("damping:tsuji");
  out.push_back("tangential:mindlin");
  if (L.rolling == RollingModel::ConstantTorque) out.push_back("rolling:constant_torque");
  if (L.rolling == RollingModel::ElasticPlastic) out.push_back("rolling:elastic_plastic");
  if (L.bond.enabled) out.push_back("bond:bonding_v2");
  return out;
}

void check_combination(const ContactLaw& L, const std::string& pair_name) {
  const auto act = active_terms(L);
  for (const auto& a : act) {
    const auto colon = a.find(':');
    const TermInfo* t = find_term(a.substr(0, colon), a.substr(colon + 1));
    if (!t) continue;
    for (const auto& ex : t->excludes)
      if (std::find(act.begin(), act.end(), ex) != act.end())
        throw std::invalid_argument("interaction " + pair_name + ": term " + a + " cannot be combined with " + ex);
  }
}

}  // namespace dem::terms
