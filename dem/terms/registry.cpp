#include "dem/terms/registry.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "common/text.hpp"
#include "dem/terms/bond_v2.hpp"
#include "dem/terms/cohesion_jkr.hpp"
#include "dem/terms/damping_tsuji.hpp"
#include "dem/terms/normal_hertz.hpp"
#include "dem/terms/normal_linear.hpp"
#include "dem/terms/rolling_cdt.hpp"
#include "dem/terms/rolling_epsd.hpp"
#include "dem/terms/tangential_mindlin.hpp"

namespace dem::terms {

namespace {

// The model selectors of the slots with more than one model (a slot with one model needs none).
constexpr Choice kRollingModels[] = {{"none", static_cast<int>(RollingModel::None)},
                                     {"constant_torque", static_cast<int>(RollingModel::ConstantTorque)},
                                     {"cdt", static_cast<int>(RollingModel::ConstantTorque), false},
                                     {"elastic_plastic", static_cast<int>(RollingModel::ElasticPlastic)},
                                     {"epsd", static_cast<int>(RollingModel::ElasticPlastic), false}};
// The normal slot's models: "hertz" (0), then the plug-in normal terms in registry order (1, 2, ...).
const std::vector<Choice>& normal_choices() {
  static const std::vector<Choice> list = [] {
    std::vector<Choice> out{{"hertz", 0}};
    for (const TermInfo& t : registry())
      if (t.hooks && std::string_view(t.slot) == "normal") out.push_back({t.model, static_cast<int>(out.size())});
    return out;
  }();
  return list;
}

const std::vector<ParamSpec>& selectors() {
  static const std::vector<ParamSpec> list = {
      {.key = "normal_model", .unit = "-", .meaning = "the normal slot's model", .type = ParamType::Choice,
       .def = 0, .mix = Mix::First,
       .get = [](const InteractionParams& p) { return static_cast<double>(p.normal_model); },
       .set = [](InteractionParams& p, double v) { p.normal_model = static_cast<int>(v); },
       .choices = normal_choices()},
      {.key = "rolling_model", .unit = "-", .meaning = "the rolling slot's model (rolling needs rolling_friction > 0)",
       .type = ParamType::Choice, .def = static_cast<int>(RollingModel::ConstantTorque), .mix = Mix::First,
       .get = [](const InteractionParams& p) { return static_cast<double>(static_cast<int>(p.rolling_model)); },
       .set = [](InteractionParams& p, double v) { p.rolling_model = static_cast<RollingModel>(static_cast<int>(v)); },
       .choices = kRollingModels},
  };
  return list;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

std::string ParamSpec::expected_text() const {
  if (expected) return expected;
  if (type == ParamType::Boolean) return "true or false";
  if (type == ParamType::Choice) return choice_list();
  const bool has_lo = std::isfinite(lo.value), has_hi = std::isfinite(hi.value);
  if (has_lo && has_hi)
    return "a number in " + std::string(lo.closed ? "[" : "(") + num(lo.value) + ", " + num(hi.value) +
           (hi.closed ? "]" : ")");
  if (has_lo) return std::string("a number ") + (lo.closed ? ">= " : "> ") + num(lo.value);
  if (has_hi) return std::string("a number ") + (hi.closed ? "<= " : "< ") + num(hi.value);
  return "a finite number";
}

std::string ParamSpec::format(double v) const {
  switch (type) {
    case ParamType::Boolean: return v != 0 ? "true" : "false";
    case ParamType::Choice:
      for (const Choice& c : choices)
        if (c.listed && c.value == static_cast<int>(v)) return c.name;
      return "?";
    case ParamType::Number: break;
  }
  return trench::text::fmt(v, 17);
}

bool ParamSpec::parse_choice(const std::string& name, double& value) const {
  for (const Choice& c : choices)
    if (name == c.name) {
      value = c.value;
      return true;
    }
  return false;
}

std::string ParamSpec::choice_list() const {
  std::vector<std::string> names;
  for (const Choice& c : choices)
    if (c.listed) names.push_back(std::string("\"") + c.name + "\"");
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k)
    s += (k == 0 ? "" : k + 1 == names.size() ? " or " : ", ") + names[k];
  return s;
}

// One row per term: adding a term is its file (with its TermDecl), a row here and its test.
const std::vector<TermInfo>& registry() {
  static const std::vector<TermInfo> table = {
      kNormalHertz, kNormalLinear, kCohesionJkr, kDampingTsuji, kTangentialMindlin, kRollingCdt, kRollingEpsd, kBondV2,
  };
  return table;
}

const TermInfo* find_term(const std::string& slot, const std::string& model) {
  for (const auto& t : registry())
    if (t.slot == slot && t.model == model) return &t;
  return nullptr;
}

const std::vector<InteractionParam>& interaction_params() {
  static const std::vector<InteractionParam> list = [] {
    std::vector<InteractionParam> out;
    auto known = [&](const char* key) {
      return std::any_of(out.begin(), out.end(), [&](const InteractionParam& q) { return std::string_view(q.spec->key) == key; });
    };
    for (const ParamSpec& s : selectors()) out.push_back({&s, nullptr});
    for (const TermInfo& t : registry())
      for (const ParamSpec& s : t.params)
        if (!s.material() && !known(s.key)) out.push_back({&s, &t});
    return out;
  }();
  return list;
}

const InteractionParam* find_param(std::string_view key) {
  for (const auto& q : interaction_params())
    if (key == q.spec->key) return &q;
  return nullptr;
}

const TermInfo* normal_plugin(int normal_model) {
  const auto& c = normal_choices();
  if (normal_model <= 0 || normal_model >= static_cast<int>(c.size())) return nullptr;
  return find_term("normal", c[normal_model].name);
}

bool valid_normal_model(int normal_model) {
  return normal_model >= 0 && normal_model < static_cast<int>(normal_choices().size());
}

void select_model(InteractionParams& p, const std::string& slot, const std::string& model) {
  const ParamSpec* sel = nullptr;
  for (const ParamSpec& s : selectors())
    if (s.key == slot + "_model") sel = &s;
  double v = 0;
  if (!sel || !sel->parse_choice(model, v))
    throw std::invalid_argument("no model '" + model + "' for the " + slot + " slot (expected " +
                                (sel ? sel->choice_list() : std::string("a slot with a model selector")) + ")");
  sel->set(p, v);
}

const ParamSpec* switch_of(const TermInfo* t) {
  if (t)
    for (const ParamSpec& s : t->params)
      if (s.is_switch) return &s;
  return nullptr;
}

double declared_default(std::string_view key) {
  const InteractionParam* q = find_param(key);
  if (!q) throw std::logic_error("stored_get: no term declares the key '" + std::string(key) + "'");
  return q->spec->def;
}

std::vector<std::string> active_terms(const ContactLaw& L) {
  std::vector<std::string> out;
  if (L.normal_plugin) out.push_back(std::string("normal:") + L.normal_plugin->model);
  if (L.jkr) out.push_back("cohesion:jkr");
  else if (!L.normal_plugin) out.push_back("normal:hertz");
  out.push_back("damping:tsuji");
  out.push_back("tangential:mindlin");
  if (L.rolling == RollingModel::ConstantTorque) out.push_back("rolling:constant_torque");
  if (L.rolling == RollingModel::ElasticPlastic) out.push_back("rolling:elastic_plastic");
  if (L.bond.enabled) out.push_back("bond:bonding_v2");
  return out;
}

std::vector<std::string> active_terms(const InteractionParams& p) {
  ContactLaw L;
  L.jkr = p.surface_energy > 0;
  L.normal_plugin = normal_plugin(p.normal_model);
  L.rolling = p.rolling_friction > 0 ? p.rolling_model : RollingModel::None;
  L.bond = p.bond;
  return active_terms(L);
}

bool is_active(const TermInfo& t, const InteractionParams& p) {
  const auto act = active_terms(p);
  return std::find(act.begin(), act.end(), std::string(t.slot) + ":" + t.model) != act.end();
}

namespace {
void check_terms(const std::vector<std::string>& act, const std::string& pair_name) {
  for (const auto& a : act) {
    const auto colon = a.find(':');
    const TermInfo* t = find_term(a.substr(0, colon), a.substr(colon + 1));
    if (!t) continue;
    for (const char* ex : t->excludes)
      if (std::find(act.begin(), act.end(), ex) != act.end())
        throw std::invalid_argument("interaction " + pair_name + ": term " + a + " cannot be combined with " + ex);
  }
}
}  // namespace

void check_combination(const ContactLaw& L, const std::string& pair_name) { check_terms(active_terms(L), pair_name); }
void check_combination(const InteractionParams& p, const std::string& pair_name) { check_terms(active_terms(p), pair_name); }

}  // namespace dem::terms
