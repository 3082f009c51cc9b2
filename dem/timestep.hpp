#pragma once
// Time-step limits (DESIGN.md §5, issue #2 §4).
//  Rayleigh step (EDEM's formula): T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766), smallest
//  over the particles present.
//  Stiffness limits: for every stiffness in play, the explicit-integration limit 2 sqrt(m/k) of
//  the oscillator it forms with its reduced mass or inertia:
//   Hertz normal  k = 2 E* sqrt(R* delta_max), delta_max the overlap of a normal impact at the
//                 case's max_impact_velocity (delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5));
//   Mindlin       k = 8 G* sqrt(R* delta_max), with the tangential reduced mass m* / 3.5
//                 (translation plus rotation of two solid spheres);
//   plug-in       a plug-in normal term's own limit (its TermHooks::stable_step, dem/terms/plugin.hpp),
//                 named "<limit_name> <pair>";
//   rolling EPSD  k_r = 2.25 S_n mu_r^2 R*^2 against the reduced rolling inertia;
//   bonds         (Bonding V2) axial S_n A and shear S_t A (each with the Hertz/Mindlin stiffness
//                 acting beside it) against the reduced mass, twist S_t J and bending S_n J/2
//                 against the reduced inertia about the centres; R_b from the smaller radius.
//                 Details and the derivation are in dem/timestep.cpp.
//  The stable step is the smallest of them. A case whose dt exceeds `fraction` x stable step is
//  refused unless forced.
//  Only what can act sets the step (issue #20): the bond limits of an interaction count only where
//  the bond scope says bonds exist or can form (a Simulation's scope comes from its bond model;
//  without one no bond can act), and a limit left out is listed in `left_out` with the reason.
#include <functional>
#include <string>
#include <vector>

#include "dem/material.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace dem {

struct TimeStepLimit {
  std::string what;   // e.g. "rayleigh soil", "hertz soil-steel"
  double step;        // s
};

// Which pairs of material indices (a <= b) can carry a bond. An empty scope means every interaction
// whose law enables bonds (the conservative reading, for set-ups that will form bonds).
using BondScope = std::function<bool(int, int)>;
// A scope for set-ups in which no bond exists or can form.
BondScope no_bonds();

struct TimeStepReport {
  double dt = 0;
  double rayleigh = 0;
  double stable = 0;
  std::string limiting;
  std::string dt_set_by;                 // what chose dt (choose_time_step), or "given"
  std::vector<TimeStepLimit> limits;
  std::vector<std::string> left_out;     // limits not counted, with why
  double ratio_to_stable() const { return stable > 0 ? dt / stable : 0; }
  double ratio_to_rayleigh() const { return rayleigh > 0 ? dt / rayleigh : 0; }
};

double rayleigh_step(double radius, double density, double shear_modulus, double poisson);

TimeStepReport compute_time_step_report(const ParticleStore& p, const MaterialTable& mats,
                                        const std::vector<Wall>& walls, double dt, double max_impact_velocity,
                                        const BondScope& bonds = {});

// The automatic step: dt = min(rayleigh_fraction x Rayleigh, 0.9 x fraction x stable step); sets
// rep.dt and names in rep.dt_set_by which of the two chose it. Returns dt.
double choose_time_step(TimeStepReport& rep, double rayleigh_fraction, double fraction);

}  // namespace dem
