#include "dem/timestep.hpp"

#include "dem/terms/param_spec.hpp"
#include "dem/terms/plugin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

namespace dem {

double rayleigh_step(double r, double rho, double G, double nu) {
  return std::numbers::pi * r * std::sqrt(rho / G) / (0.1631 * nu + 0.8766);
}

namespace {
struct Size {
  double r_min = std::numeric_limits<double>::infinity();
  double r_max = 0;
};
}  // namespace

BondScope no_bonds() {
  return [](int, int) { return false; };
}

double choose_time_step(TimeStepReport& rep, double rayleigh_fraction, double fraction) {
  const double by_rayleigh = rayleigh_fraction * rep.rayleigh, by_stable = 0.9 * fraction * rep.stable;
  std::ostringstream os;
  if (by_rayleigh <= by_stable)
    os << rayleigh_fraction << " x Rayleigh step";
  else
    os << "0.9 x " << fraction << " x stable step (" << rep.limiting << ")";
  rep.dt = std::min(by_rayleigh, by_stable);
  rep.dt_set_by = os.str();
  return rep.dt;
}

TimeStepReport compute_time_step_report(const ParticleStore& p, const MaterialTable& mats,
                                        const std::vector<Wall>& walls, double dt, double v,
                                        const BondScope& bond_scope) {
  TimeStepReport rep;
  rep.dt = dt;
  rep.dt_set_by = "given";
  std::map<int, Size> sizes;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Size& s = sizes[p.material[i]];
    s.r_min = std::min(s.r_min, p.radius[i]);
    s.r_max = std::max(s.r_max, p.radius[i]);
  }
  rep.rayleigh = std::numeric_limits<double>::infinity();
  for (auto& [m, s] : sizes) {
    const Material& M = mats.material(m);
    double tr = rayleigh_step(s.r_min, M.density, M.shear_modulus, M.poisson);
    rep.limits.push_back({"rayleigh " + M.name, tr});
    rep.rayleigh = std::min(rep.rayleigh, tr);
  }
  // ra, rb: the smallest radii of the two materials; ma, mb their masses (rb = inf for a wall)
  auto contact_limits = [&](const std::string& tag, const ContactLaw& L, double R, double mstar, double Iroll,
                            double ra, double rb, double ma, double mb, bool bondable) {
    const double dmax = std::pow(15.0 * mstar * v * v / (16.0 * L.E_star * std::sqrt(R)), 0.4);
    const double a = std::sqrt(R * dmax);
    const double Sn = 2 * L.E_star * a, St = 8 * L.G_star * a;
    rep.limits.push_back({"hertz " + tag, 2 * std::sqrt(mstar / Sn)});
    rep.limits.push_back({"mindlin " + tag, 2 * std::sqrt(mstar / 3.5 / St)});
    if (L.normal_plugin && L.normal_plugin->hooks->stable_step)   // a plug-in term's own limit (terms/plugin.hpp)
      rep.limits.push_back({std::string(L.normal_plugin->hooks->limit_name) + " " + tag,
                            L.normal_plugin->hooks->stable_step(L.plugin_law, mstar)});
    if (L.rolling == RollingModel::ElasticPlastic) {
      const double kr = 2.25 * Sn * L.mu_r * L.mu_r * R * R;
      rep.limits.push_back({"rolling " + tag, 2 * std::sqrt(Iroll / kr)});
    }
    if (L.bond.enabled && !bondable)
      rep.left_out.push_back("bond " + tag + ": no bond exists or can form");
    if (L.bond.enabled && bondable) {
      // Bonding V2 (dem/terms/bond_v2.hpp) between the smallest spheres of the two materials
      // (bond stiffness ~ r^2, mass ~ r^3: the smallest give the shortest period).
      //  axial    k = S_n A (+ Hertz in parallel when compressed) against m*
      //  shear    k = S_t A (+ Mindlin) against m_t, 1/m_t = 1/m_a + 1/m_b + l_a^2/I_a + l_b^2/I_b
      //           (the bond point moves by translation and by rotation about each centre; equal
      //           spheres touching: m_t = m*/3.5)
      //  twist    k = S_t J    against I* = 1/(1/I_a + 1/I_b), I = 2/5 m r^2 about the centres
      //  bending  k = S_n J/2  against the same I* (antisymmetric rotation of the two spheres)
      // with R_b = disk_scale x min(r_a, r_b), lever arms at the largest formation gap
      // l = r + (f - 1)(r_a + r_b)/2 (f the contact radius factor), the stiffest spread 1 + s_k.
      const BondParams& b = L.bond;
      const double smax = 1 + b.stiffness_spread;
      const double Rb = b.disk_scale * std::min(ra, rb);
      const double A = std::numbers::pi * Rb * Rb, J = std::numbers::pi * std::pow(Rb, 4) / 2;
      const double Ia = 0.4 * ma * ra * ra, Ib = 0.4 * mb * rb * rb;
      const double gap2 = 0.5 * std::max(0.0, b.contact_radius_factor - 1) * (ra + rb);
      const double la = ra + gap2, lb = rb + gap2;
      const double mt = 1 / (1 / ma + 1 / mb + la * la / Ia + lb * lb / Ib);
      const double Ired = 1 / (1 / Ia + 1 / Ib);
      rep.limits.push_back({"bond axial " + tag, 2 * std::sqrt(mstar / (smax * b.normal_stiffness * A + Sn))});
      rep.limits.push_back({"bond shear " + tag, 2 * std::sqrt(mt / (smax * b.shear_stiffness * A + St))});
      rep.limits.push_back({"bond twist " + tag, 2 * std::sqrt(Ired / (smax * b.shear_stiffness * J))});
      rep.limits.push_back({"bond bending " + tag, 2 * std::sqrt(Ired / (smax * b.normal_stiffness * J / 2))});
    }
  };
  // particle-particle: the smallest spheres of each pair of materials present
  for (auto& [a, sa] : sizes)
    for (auto& [b, sb] : sizes) {
      if (b < a || !mats.has_interaction(a, b)) continue;
      const Material &A = mats.material(a), &B = mats.material(b);
      const double ra = sa.r_min, rb = sb.r_min;
      const double ma = A.density * 4.0 / 3 * std::numbers::pi * ra * ra * ra;
      const double mb = B.density * 4.0 / 3 * std::numbers::pi * rb * rb * rb;
      const double R = ra * rb / (ra + rb), ms = ma * mb / (ma + mb);
      const double Ia = 0.4 * ma * ra * ra + ma * ra * ra, Ib = 0.4 * mb * rb * rb + mb * rb * rb;
      const bool bondable = !bond_scope || bond_scope(a, b);
      contact_limits(A.name + "-" + B.name, mats.law(a, b), R, ms, 1 / (1 / Ia + 1 / Ib), ra, rb, ma, mb, bondable);
    }
  // particle-wall
  std::map<int, bool> wall_mats;
  for (const auto& w : walls) wall_mats[w.material] = true;
  for (auto& [a, sa] : sizes)
    for (auto& [wm, _] : wall_mats) {
      if (!mats.has_interaction(a, wm)) continue;
      const Material& A = mats.material(a);
      const double r = sa.r_min, m = A.density * 4.0 / 3 * std::numbers::pi * r * r * r;
      ContactLaw L = mats.law(a, wm);
      L.bond.enabled = false;   // walls are never bonded
      contact_limits(A.name + "-" + mats.material(wm).name + " (wall)", L, r, m, 1.4 * m * r * r, r, r, m, m, false);
    }
  rep.stable = std::numeric_limits<double>::infinity();
  for (const auto& l : rep.limits)
    if (l.step < rep.stable) {
      rep.stable = l.step;
      rep.limiting = l.what;
    }
  return rep;
}

}  // namespace dem
