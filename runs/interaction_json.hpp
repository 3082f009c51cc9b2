#pragma once
// One interaction's parameters as JSON, from the contact terms' own declarations
// (dem::terms::interaction_params(), dem/terms/registry.hpp) instead of a list per writer (issue
// #22: adding a term needs only its file, its registry row and its test). Used by the run summary
// (runs/summary.cpp), the soil bin's report (case_io/soil_bin_case.cpp) and the lab runs' soil
// (lab/job/lab_job.cpp).
//
// Each key is the registry's; a switched term's keys (the bond's, "bond_*") go into an object named
// after its switch ("bond"), without the prefix, and only while the switch is on. Numbers are
// written as numbers, booleans as booleans, a choice by its name. The keys a writer has always
// written (`always`, registry keys) are written every time; any other key only where its value
// differs from the reference (the key's declared default, or `reference`'s value), so what a
// writer wrote for an existing input stays byte for byte what it was, and a new term's keys appear
// where they matter.
#include <span>

#include <nlohmann/json.hpp>

#include "dem/material.hpp"

namespace trench {

struct InteractionJsonStyle {
  std::span<const char* const> always;   // registry keys written whatever their value
  bool units = false;                    // key + "_" + unit: surface_energy_J_m2, normal_strength_Pa
};

// `reference`: where the other keys are compared (null: each key's declared default).
nlohmann::json interaction_json(const dem::InteractionParams& p, const InteractionJsonStyle& style,
                                const dem::InteractionParams* reference = nullptr);

}  // namespace trench
