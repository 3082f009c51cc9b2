#include "diagnosis/effects.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <system_error>

namespace diagnosis {

namespace {

std::string shortest(double v) {
  char b[64];
  auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

}  // namespace

double Effect::operator[](const std::string& p) const {
  auto it = values.find(p);
  if (it == values.end()) throw EffectError("effect '" + name() + "': no parameter '" + p + "'");
  return it->second;
}

std::string Effect::text() const {
  std::string s = name();
  char sep = ':';
  for (const auto& p : def->params) {
    s += sep;
    s += p.name + "=" + shortest((*this)[p.name]);
    sep = ',';
  }
  return s;
}

const EffectDef* find_effect(const std::string& name) {
  for (const auto& d : effect_registry())
    if (d.name == name) return &d;
  return nullptr;
}

std::string effect_names() {
  std::string s;
  for (const auto& d : effect_registry()) s += (s.empty() ? "" : ", ") + d.name;
  return s;
}

const EffectParam* find_param(const EffectDef& d, const std::string& name) {
  for (const auto& p : d.params)
    if (p.name == name) return &p;
  return nullptr;
}

std::string param_names(const EffectDef& d) {
  std::string s;
  for (const auto& p : d.params) s += (s.empty() ? "" : ", ") + p.name;
  return s.empty() ? "(none)" : s;
}

std::string check_param_value(const EffectParam& p, double v) {
  const std::string range = "[" + shortest(p.lo) + ", " + shortest(p.hi) + "]" + (p.unit == "-" ? "" : " " + p.unit);
  if (!std::isfinite(v) || v < p.lo || v > p.hi)
    return (p.integer ? "a whole number in " : "a value in ") + range + " (" + p.what + ")";
  if (p.integer && v != std::floor(v)) return "a whole number in " + range + " (" + p.what + ")";
  return "";
}

Effect make_effect(const std::string& name, const EffectValues& given) {
  const EffectDef* d = find_effect(name);
  if (!d) throw EffectError("unknown effect '" + name + "' (expected one of: " + effect_names() + ")");
  Effect e;
  e.def = d;
  for (const auto& [k, v] : given) {
    const EffectParam* p = find_param(*d, k);
    if (!p) throw EffectError("effect '" + name + "': unknown parameter '" + k + "' (expected one of: " + param_names(*d) + ")");
    const std::string bad = check_param_value(*p, v);
    if (!bad.empty()) throw EffectError("effect '" + name + "': parameter '" + k + "': expected " + bad + " (got " + shortest(v) + ")");
  }
  for (const auto& p : d->params) {
    auto it = given.find(p.name);
    e.values[p.name] = it == given.end() ? p.def : it->second;
  }
  if (d->check) {
    const auto [key, expected] = d->check(e.values);
    if (!key.empty())
      throw EffectError("effect '" + name + "': parameter '" + key + "': expected " + expected + " (got " +
                        shortest(e.values.at(key)) + ")");
  }
  return e;
}

Effect parse_effect(const std::string& text) {
  const std::string where = "--effect '" + text + "'";
  const auto colon = text.find(':');
  const std::string name = trim(text.substr(0, colon));
  if (name.empty()) throw EffectError(where + ": expected NAME or NAME:param=value,param=value");
  const EffectDef* d = find_effect(name);
  if (!d) throw EffectError(where + ": unknown effect '" + name + "' (expected one of: " + effect_names() + ")");
  EffectValues given;
  if (colon != std::string::npos) {
    const std::string rest = text.substr(colon + 1);
    std::size_t pos = 0;
    while (pos <= rest.size()) {
      const auto comma = rest.find(',', pos);
      const std::string item = trim(rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
      pos = comma == std::string::npos ? rest.size() + 1 : comma + 1;
      const auto eq = item.find('=');
      if (item.empty() || eq == std::string::npos)
        throw EffectError(where + ": expected param=value after ':' and each ',' (got '" + item + "'; parameters of " + name +
                          ": " + param_names(*d) + ")");
      const std::string key = trim(item.substr(0, eq)), val = trim(item.substr(eq + 1));
      const EffectParam* p = find_param(*d, key);
      if (!p)
        throw EffectError(where + ": unknown parameter '" + key + "' of effect '" + name + "' (expected one of: " +
                          param_names(*d) + ")");
      if (given.count(key)) throw EffectError(where + ": parameter '" + key + "' given twice");
      double v = 0;
      const auto r = std::from_chars(val.data(), val.data() + val.size(), v);
      if (val.empty() || r.ec != std::errc() || r.ptr != val.data() + val.size())
        throw EffectError(where + ": parameter '" + key + "': expected a number (got '" + val + "')");
      const std::string bad = check_param_value(*p, v);
      if (!bad.empty()) throw EffectError(where + ": parameter '" + key + "': expected " + bad + " (got " + val + ")");
      given[key] = v;
    }
  }
  try {
    return make_effect(name, given);
  } catch (const EffectError& e) {
    throw EffectError(where + ": " + e.what());
  }
}

std::vector<AppliedEffect> apply_effects(const std::vector<Effect>& effects, TrenchSetup& setup) {
  std::vector<const Effect*> order;
  for (const auto& e : effects) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(), [](const Effect* a, const Effect* b) { return a->def->order < b->def->order; });
  std::vector<AppliedEffect> out;
  for (const Effect* e : order) {
    try {
      out.push_back({*e, e->def->apply(e->values, setup)});
    } catch (const EffectError& x) {
      throw EffectError("effect '" + e->text() + "': " + x.what());
    }
  }
  return out;
}

}  // namespace diagnosis
