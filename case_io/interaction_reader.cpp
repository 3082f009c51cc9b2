#include "case_io/interaction_reader.hpp"

#include <stdexcept>

#include "dem/terms/registry.hpp"

namespace trench::cases {

namespace {

using dem::terms::InteractionParam;
using dem::terms::ParamSpec;
using dem::terms::ParamType;
using dem::terms::TermInfo;
using dem::terms::switch_of;

bool bond_term(const TermInfo* t) { return t && std::string(t->slot) == "bond"; }

// The value of a given key, checked against its declaration.
double read_value(TableReader& r, const ParamSpec& s, const std::string& key) {
  switch (s.type) {
    case ParamType::Boolean: return r.boolean(key, false) ? 1.0 : 0.0;
    case ParamType::Choice: {
      double v = 0;
      if (!s.parse_choice(r.string(key), v)) r.fail(key, s.choice_list());
      return v;
    }
    case ParamType::Number: break;
  }
  const double v = r.number(key);
  if (!s.admits(v)) r.fail(key, s.expected_text());
  return v;
}

}  // namespace

void read_interaction(TableReader& r, dem::InteractionParams& p, const InteractionReading& how,
                      const std::string& pair_name) {
  const bool entry = how.mode == InteractionReading::Mode::Entry;
  const auto& params = dem::terms::interaction_params();
  // 1. the terms' switches
  for (const TermInfo& t : dem::terms::registry()) {
    const ParamSpec* sw = switch_of(&t);
    if (!sw || (bond_term(&t) && !how.bonds)) continue;
    bool on = false;
    if (entry) {
      for (const ParamSpec& s : t.params)
        if (s.required && r.has(how.prefix + s.key)) on = true;
    } else {
      on = r.boolean(how.prefix + sw->key, sw->get(p) != 0);
    }
    sw->set(p, on ? 1.0 : 0.0);
  }
  // 2. the values: the slot selectors first, then each term's keys
  for (const InteractionParam& q : params) {
    const ParamSpec& s = *q.spec;
    if (s.is_switch || (bond_term(q.term) && !how.bonds)) continue;
    const ParamSpec* sw = switch_of(q.term);
    // an entry's keys of a switched-off term are not read: finish() refuses them as unknown
    if (entry && sw && sw->get(p) == 0) continue;
    const std::string key = how.prefix + s.key;
    if (r.has(key)) {
      s.set(p, read_value(r, s, key));
      continue;
    }
    // a required key is needed where its term is on: switched on, or chosen by the slot selectors
    // read above (the linear spring-dashpot's stiffness where normal_model selects it)
    const bool on = sw ? sw->get(p) != 0 : q.term && dem::terms::is_active(*q.term, p);
    if (s.required && on) {
      if (entry) r.fail(key, s.type == ParamType::Number ? "a number" : s.expected_text());
      if (!s.admits(s.get(p)))
        r.fail(key, s.expected_text() + (sw ? " (" + how.prefix + sw->key + " = true needs it)" : std::string()));
    }
  }
  // 3. the combination of terms
  try {
    dem::terms::check_combination(p, pair_name);
  } catch (const std::invalid_argument& e) {
    throw CaseError(r.location("") + ": [" + r.where() + "] " + e.what());
  }
}

}  // namespace trench::cases
