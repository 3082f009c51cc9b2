#include "runs/interaction_json.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "dem/terms/registry.hpp"

namespace trench {

namespace {

// "J/m^2" -> "_J_m2"; nothing for "-" and "bool".
std::string unit_suffix(const char* unit) {
  const std::string u = unit;
  if (u == "-" || u == "bool") return "";
  std::string s = "_";
  for (char c : u)
    if (c == '/') s += '_';
    else if (c != '^') s += c;
  return s;
}

nlohmann::json value(const dem::terms::ParamSpec& s, double v) {
  switch (s.type) {
    case dem::terms::ParamType::Boolean: return v != 0;
    case dem::terms::ParamType::Choice: return s.format(v);
    case dem::terms::ParamType::Number: break;
  }
  return v;
}

}  // namespace

nlohmann::json interaction_json(const dem::InteractionParams& p, const InteractionJsonStyle& style,
                                const dem::InteractionParams* reference) {
  nlohmann::json j = nlohmann::json::object();
  auto always = [&](const char* key) {
    return std::any_of(style.always.begin(), style.always.end(), [&](const char* k) { return std::strcmp(k, key) == 0; });
  };
  for (const auto& q : dem::terms::interaction_params()) {
    const dem::terms::ParamSpec& s = *q.spec;
    if (s.is_switch) continue;   // its object stands for it
    const dem::terms::ParamSpec* sw = dem::terms::switch_of(q.term);
    if (sw && sw->get(p) == 0) continue;   // a switched-off term writes nothing
    const double v = s.get(p);
    if (!always(s.key) && v == (reference ? s.get(*reference) : s.def)) continue;
    std::string key = s.key;
    nlohmann::json* into = &j;
    if (sw) {
      const std::string prefix = std::string(sw->key) + "_";
      if (key.rfind(prefix, 0) == 0) key = key.substr(prefix.size());
      into = &j[sw->key];
    }
    (*into)[style.units ? key + unit_suffix(s.unit) : key] = value(s, v);
  }
  return j;
}

}  // namespace trench
