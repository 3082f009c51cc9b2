#include "runs/summary.hpp"

#include "dem/terms/registry.hpp"

namespace trench {

nlohmann::json simulation_summary(const dem::Simulation& sim) {
  nlohmann::json j;
  j["version"] = TRENCH_VERSION;
  j["particles"] = sim.particles.size();
  j["steps"] = sim.step_count;
  j["simulated_time_s"] = sim.time;
  j["threads"] = sim.params.threads;
  const auto& ts = sim.time_step_report();
  j["dt"] = ts.dt;
  j["rayleigh_step"] = ts.rayleigh;
  j["stable_step"] = ts.stable;
  j["stable_step_limited_by"] = ts.limiting;
  j["dt_set_by"] = ts.dt_set_by;
  j["time_step_limits_left_out"] = ts.left_out;
  j["dt_over_stable"] = ts.ratio_to_stable();
  j["dt_over_rayleigh"] = ts.ratio_to_rayleigh();
  for (const auto& l : ts.limits) j["time_step_limits"][l.what] = l.step;
  j["skin_m"] = sim.skin();
  j["neighbor_rebuilds"] = sim.rebuilds;
  j["contacts"] = sim.contact_count();
  j["wall_contacts"] = sim.wall_contact_count();
  j["kinetic_energy_J"] = sim.kinetic_energy();
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    j["stage_seconds"][dem::stage_name(static_cast<dem::Stage>(s))] = sim.timers.seconds[s];
  const auto& M = sim.materials;
  for (int a = 0; a < M.size(); ++a) {
    const auto& m = M.material(a);
    j["materials"][m.name] = {{"density", m.density}, {"youngs_modulus", m.youngs_modulus},
                              {"shear_modulus", m.shear_modulus}, {"poisson", m.poisson}};
    for (int b = a; b < M.size(); ++b) {
      if (!M.has_interaction(a, b)) continue;
      const auto& L = M.law(a, b);
      const auto& p = M.interaction(a, b);
      nlohmann::json e = {{"terms", dem::terms::active_terms(L)},
                          {"restitution", p.restitution},
                          {"damping_model", p.damping_rule == dem::DampingRule::Exact ? "exact" : "edem"},
                          {"beta", L.beta},
                          {"static_friction", L.mu_s},
                          {"rolling_friction", L.mu_r},
                          {"rolling_model", dem::to_string(L.rolling)},
                          {"surface_energy", L.gamma},
                          {"E_star", L.E_star},
                          {"G_star", L.G_star}};
      if (L.bond.enabled)
        e["bond"] = {{"normal_stiffness", L.bond.normal_stiffness}, {"shear_stiffness", L.bond.shear_stiffness},
                     {"normal_strength", L.bond.normal_strength}, {"shear_strength", L.bond.shear_strength},
                     {"disk_scale", L.bond.disk_scale}, {"contact_radius_factor", L.bond.contact_radius_factor},
                     {"stiffness_spread", L.bond.stiffness_spread}, {"strength_spread", L.bond.strength_spread},
                     {"break_on_separation", L.bond.break_on_separation}};
      j["interactions"][m.name + "-" + M.material(b).name] = e;
    }
  }
  return j;
}

}  // namespace trench
