#pragma once
// The resolved set-up of a run as JSON, written into every output (DESIGN.md §7.8): particles,
// dt and its limits, the terms and parameters of every interaction, stage timings.
#include <nlohmann/json.hpp>

#include "dem/simulation.hpp"

namespace trench {
nlohmann::json simulation_summary(const dem::Simulation& sim);
}
