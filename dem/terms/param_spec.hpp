#pragma once
// What a contact term declares about itself (issue #22, "terms own their parameters"): its slot and
// model, its parameters (the case-file key, unit, meaning, default, valid range with the words of
// what is expected, the rule that mixes two layers' values, and where the value lives in
// InteractionParams), its per-contact history slots (dem/history.hpp) and what it cannot be
// combined with. Each term file in dem/terms/ holds one `inline constexpr TermDecl`;
// dem/terms/registry.cpp lists them, one row each, and everything that reads, checks, mixes or
// writes interaction parameters goes through that list (case_io/interaction_reader.cpp,
// dem::mix_interactions, the soil bin's summary, calibration keys); the history layouts of the
// simulation and the tool are built from the declared slots (dem::HistoryLayout::for_laws).
//
// The contact kernel reads the resolved ContactLaw (for a plug-in term, the hooks its resolved law
// points to) and, by key, its history slots.
#include <cmath>
#include <limits>
#include <span>
#include <string>

#include "dem/history.hpp"
#include "dem/material.hpp"

namespace dem::terms {

enum class ParamType { Number, Boolean, Choice };

// How the soil bin mixes two layers' values for their cross-layer pair (dem::mix_interactions).
enum class Mix {
  First,        // the first layer's value (model choices)
  Arithmetic,   // (a + b) / 2
  Geometric,    // sqrt(a b)
  Min,          // the weaker
  All,          // boolean and
};

// The mixed value of a and b by rule m.
inline double mixed(Mix m, double a, double b) {
  switch (m) {
    case Mix::First: return a;
    case Mix::Arithmetic: return 0.5 * (a + b);
    case Mix::Geometric: return std::sqrt(a * b);
    case Mix::Min: return a < b ? a : b;
    case Mix::All: return a != 0 && b != 0 ? 1.0 : 0.0;
  }
  return a;
}

struct Bound {
  double value;
  bool closed;   // the bound itself is admitted
};
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Bound kNoLower{-kInf, false};
inline constexpr Bound kNoUpper{kInf, false};

// One name of a choice parameter; `listed` = false for an alias (accepted, not offered).
struct Choice {
  const char* name;
  int value;
  bool listed = true;
};

struct ParamSpec {
  const char* key;       // case-file key (prefixed "steel_" for a soil bin layer's soil-steel pair)
  const char* unit;      // "-" for none
  const char* meaning;
  ParamType type = ParamType::Number;
  double def = 0;        // default (Boolean: 0 / 1; Choice: the value of the default name)
  Bound lo = kNoLower;
  Bound hi = kNoUpper;
  const char* expected = nullptr;   // what the refusal says is expected; null: from the bounds
  Mix mix = Mix::First;
  // where the value lives (Boolean as 0 / 1, Choice as its value); null for material data
  double (*get)(const InteractionParams&) = nullptr;
  void (*set)(InteractionParams&, double) = nullptr;
  std::span<const Choice> choices = {};
  // a [[interactions]] entry must give it when its term is on (no default there)
  bool required = false;
  // the term's on/off switch (Boolean): in a [[interactions]] entry the term is on when any of its
  // required keys is given; where values are overridden (soil bin layers, lab soil) the key is read
  bool is_switch = false;

  bool material() const { return get == nullptr; }
  bool admits(double v) const {
    if (type != ParamType::Number) return true;
    const bool above = lo.closed ? v >= lo.value : v > lo.value;
    const bool below = hi.closed ? v <= hi.value : v < hi.value;
    return std::isfinite(v) && above && below;
  }
  // "a number >= 0", "a number in (0, 1]", or the declared words.
  std::string expected_text() const;
  // the value as a case file writes it: a number with 17 digits, true / false, the choice's name
  std::string format(double v) const;
  // the value of a choice's name (aliases included); false when it names none
  bool parse_choice(const std::string& name, double& value) const;
  // "\"a\", \"b\" or \"c\"" (the listed names)
  std::string choice_list() const;
};

struct TermHooks;   // dem/terms/plugin.hpp

struct TermDecl {
  const char* slot;     // normal, cohesion, damping, tangential, rolling, bond
  const char* model;
  const char* header;   // the file that implements it
  std::span<const ParamSpec> params;
  // its per-contact history slots (dem/history.hpp: placed in every contact's record where the
  // term can act, read by the term through ContactHistory)
  std::span<const HistorySlotDecl> history;
  std::span<const char* const> excludes;   // "slot:model" entries it cannot be combined with
  const char* source;   // paper / manual and equation
  std::span<const char* const> bond_state = {};   // what a bond keeps per bond (dem/bonds.hpp)
  // a plug-in term's storage, resolution, kernel and time-step limit (dem/terms/plugin.hpp); null
  // for the shipped terms, which dem/contact_law.hpp composes at compile time
  const TermHooks* hooks = nullptr;
};

}  // namespace dem::terms
