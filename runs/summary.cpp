#include "runs/summary.hpp"

#include "dem/terms/registry.hpp"
#include "runs/interaction_json.hpp"

namespace trench {

namespace {
// The interaction keys the summary has always written (runs/interaction_json.hpp: any other only
// where it differs from its default).
constexpr const char* kSummaryKeys[] = {"restitution",
                                        "damping_model",
                                        "static_friction",
                                        "rolling_friction",
                                        "rolling_model",
                                        "surface_energy",
                                        "bond_normal_stiffness",
                                        "bond_shear_stiffness",
                                        "bond_normal_strength",
                                        "bond_shear_strength",
                                        "bond_disk_scale",
                                        "bond_contact_radius_factor",
                                        "bond_stiffness_spread",
                                        "bond_strength_spread",
                                        "bond_break_on_separation"};
}  // namespace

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
      nlohmann::json e = interaction_json(p, {kSummaryKeys, false});
      e["terms"] = dem::terms::active_terms(L);
      e["rolling_model"] = dem::to_string(L.rolling);   // as resolved: none where rolling_friction = 0
      e["beta"] = L.beta;
      e["E_star"] = L.E_star;
      e["G_star"] = L.G_star;
      j["interactions"][m.name + "-" + M.material(b).name] = e;
    }
  }
  return j;
}

}  // namespace trench
