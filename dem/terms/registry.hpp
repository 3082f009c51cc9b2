#pragma once
// The checked-in registry of contact terms (DESIGN.md §3, §7.2, §7.5): for each term its slot,
// model name, parameters with units, history slots by name and what it cannot be combined
// with. The case reader validates interaction entries against it and every output lists the
// resolved terms of each pair (term_report).
#include <string>
#include <vector>

#include "dem/material.hpp"

namespace dem::terms {

struct ParamInfo {
  std::string key;    // case-file key in [[interactions]] (or "material" for material data)
  std::string unit;
  std::string meaning;
};

struct TermInfo {
  std::string slot;   // normal, cohesion, damping, tangential, rolling, bond
  std::string model;  // hertz, jkr, tsuji, mindlin, constant_torque, elastic_plastic, bonding_v2
  std::string header; // file that implements it
  std::vector<ParamInfo> params;
  std::vector<std::string> history;
  std::vector<std::string> excludes;   // "slot:model" entries it cannot be combined with
  std::string source;  // paper / manual and equation
};

const std::vector<TermInfo>& registry();
const TermInfo* find_term(const std::string& slot, const std::string& model);

// The terms a resolved law switches on, as "slot:model" strings, in slot order.
std::vector<std::string> active_terms(const ContactLaw& L);

// Throws std::invalid_argument naming the pair when the law combines excluded terms.
void check_combination(const ContactLaw& L, const std::string& pair_name);

}  // namespace dem::terms
