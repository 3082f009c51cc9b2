#pragma once
// The checked-in registry of contact terms (DESIGN.md §3, §7.2, §7.5), built from the terms' own
// declarations (dem/terms/param_spec.hpp: each term file holds one TermDecl; registry.cpp lists
// them, one row each). For each term: its slot, model name, parameters (key, unit, default, valid
// range, mixing rule), history slots by name and what it cannot be combined with. The one
// interaction reader (case_io/interaction_reader.hpp), the soil bin's mixer and summary and the
// calibration's key list read the parameters from here; every output lists the resolved terms of
// each pair (active_terms).
#include <string>
#include <string_view>
#include <vector>

#include "dem/material.hpp"
#include "dem/terms/param_spec.hpp"

namespace dem::terms {

using TermInfo = TermDecl;

// The terms, in registry order.
const std::vector<TermInfo>& registry();
const TermInfo* find_term(const std::string& slot, const std::string& model);

// One interaction key: its declaration and the term that declares it (null for a slot's model
// selector such as rolling_model, declared by the registry). Keys declared by two terms (the
// rolling models' rolling_friction) appear once, with the first declaration.
struct InteractionParam {
  const ParamSpec* spec;
  const TermInfo* term;
};
// The interaction keys in reading order: the slot selectors, then the terms' keys in registry order
// (material data excluded).
const std::vector<InteractionParam>& interaction_params();
const InteractionParam* find_param(std::string_view key);

// The plug-in normal term (dem/terms/plugin.hpp) a normal_model value selects; null for hertz (0)
// or a value no choice has.
const TermInfo* normal_plugin(int normal_model);
bool valid_normal_model(int normal_model);
// Sets the slot's selector ("normal", "rolling") to the named model; throws std::invalid_argument
// listing the choices for an unknown one.
void select_model(InteractionParams& p, const std::string& slot, const std::string& model);

// The term's on/off key (ParamSpec::is_switch, as the bond's `bond`); null for a term without one
// or for null.
const ParamSpec* switch_of(const TermInfo* t);

// The terms a resolved law switches on, as "slot:model" strings, in slot order.
std::vector<std::string> active_terms(const ContactLaw& L);
// The same for unresolved parameters (the rule of MaterialTable's resolution: cohesion where
// surface_energy > 0, rolling where rolling_friction > 0, the bond where bond.enabled).
std::vector<std::string> active_terms(const InteractionParams& p);
bool is_active(const TermInfo& t, const InteractionParams& p);

// Throws std::invalid_argument naming the pair when the law combines excluded terms.
void check_combination(const ContactLaw& L, const std::string& pair_name);
void check_combination(const InteractionParams& p, const std::string& pair_name);

}  // namespace dem::terms
