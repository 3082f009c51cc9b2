// The registry built from the terms' own declarations (dem/terms/param_spec.hpp, registry.hpp).
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "dem/terms/registry.hpp"

using namespace dem;
using namespace dem::terms;

TEST_CASE("registry: every term declares its slot, model, header and source once", "[dem][terms][registry]") {
  std::set<std::string> seen;
  for (const TermInfo& t : registry()) {
    INFO(t.slot << ":" << t.model);
    CHECK(seen.insert(std::string(t.slot) + ":" + t.model).second);
    CHECK(std::string(t.header).rfind("dem/terms/", 0) == 0);
    CHECK(std::string(t.source).size() > 10);
    CHECK(find_term(t.slot, t.model) == &t);
    for (const char* ex : t.excludes) {
      const std::string e = ex;
      const auto colon = e.find(':');
      REQUIRE(colon != std::string::npos);
      CHECK(find_term(e.substr(0, colon), e.substr(colon + 1)) != nullptr);   // excludes name real terms
    }
  }
  CHECK(find_term("normal", "hertz") != nullptr);
  CHECK(find_term("normal", "nonsense") == nullptr);
}

TEST_CASE("registry: a key declared twice is declared the same", "[dem][terms][registry]") {
  for (const TermInfo& t : registry())
    for (const ParamSpec& s : t.params) {
      if (s.material()) continue;
      const InteractionParam* q = find_param(s.key);
      REQUIRE(q);
      INFO(s.key);
      CHECK(std::string(q->spec->unit) == s.unit);
      CHECK(q->spec->def == s.def);
      CHECK(q->spec->lo.value == s.lo.value);
      CHECK(q->spec->lo.closed == s.lo.closed);
      CHECK(q->spec->hi.value == s.hi.value);
      CHECK(q->spec->mix == s.mix);
      CHECK(q->spec->type == s.type);
    }
}

TEST_CASE("registry: the declared defaults are InteractionParams' defaults", "[dem][terms][registry]") {
  const InteractionParams p;
  for (const auto& q : interaction_params()) {
    INFO(q.spec->key);
    REQUIRE(q.spec->get);
    REQUIRE(q.spec->set);
    CHECK(q.spec->get(p) == q.spec->def);
    // the accessors reach one field each: setting one key leaves the others alone
    InteractionParams m;
    const double v = q.spec->type == ParamType::Number ? q.spec->def + 0.125 : q.spec->def == 0 ? 1 : 0;
    q.spec->set(m, v);
    CHECK(q.spec->get(m) == v);
    for (const auto& o : interaction_params())
      if (o.spec != q.spec) CHECK(o.spec->get(m) == o.spec->get(p));
  }
}

TEST_CASE("registry: checks, their words and the written form", "[dem][terms][registry]") {
  const ParamSpec& e = *find_param("restitution")->spec;
  CHECK(e.admits(1.0));
  CHECK(e.admits(1e-9));
  CHECK_FALSE(e.admits(0.0));
  CHECK_FALSE(e.admits(1.0000001));
  CHECK_FALSE(e.admits(std::nan("")));
  CHECK(e.expected_text() == "a coefficient of restitution in (0, 1]");
  CHECK(e.required);
  const ParamSpec& mu = *find_param("static_friction")->spec;
  CHECK(mu.admits(0.0));
  CHECK_FALSE(mu.admits(-1e-12));
  CHECK_FALSE(mu.admits(kInf));
  CHECK(mu.expected_text() == "a number >= 0");
  CHECK(find_param("bond_normal_stiffness")->spec->expected_text() == "a number > 0");
  CHECK(find_param("bond_strength_spread")->spec->expected_text() == "a fraction in [0, 1)");
  CHECK(find_param("bond_contact_radius_factor")->spec->expected_text() == "a factor >= 1");
  const ParamSpec& rm = *find_param("rolling_model")->spec;
  CHECK(find_param("rolling_model")->term == nullptr);   // a slot selector
  CHECK(rm.choice_list() == "\"none\", \"constant_torque\" or \"elastic_plastic\"");
  double v = -1;
  CHECK(rm.parse_choice("epsd", v));   // an alias
  CHECK(v == static_cast<int>(RollingModel::ElasticPlastic));
  CHECK_FALSE(rm.parse_choice("sticky", v));
  CHECK(rm.format(v) == "elastic_plastic");
  CHECK(find_param("damping_model")->spec->choice_list() == "\"exact\" or \"edem\"");
  CHECK(find_param("bond")->spec->format(1) == "true");
  CHECK(mu.format(0.1) == "0.10000000000000001");
  CHECK(find_param("rolling_friction")->term == find_term("rolling", "constant_torque"));
  CHECK(find_param("youngs_modulus|shear_modulus") == nullptr);   // material data is not an interaction key
  CHECK(find_param("no_such_key") == nullptr);
}

TEST_CASE("registry: active terms and excluded combinations", "[dem][terms][registry]") {
  InteractionParams p;
  CHECK(active_terms(p) == std::vector<std::string>{"normal:hertz", "damping:tsuji", "tangential:mindlin"});
  p.surface_energy = 0.1;
  p.rolling_friction = 0.2;
  p.rolling_model = RollingModel::ElasticPlastic;
  p.bond.enabled = true;
  CHECK(active_terms(p) == std::vector<std::string>{"cohesion:jkr", "damping:tsuji", "tangential:mindlin",
                                                    "rolling:elastic_plastic", "bond:bonding_v2"});
  CHECK(is_active(*find_term("bond", "bonding_v2"), p));
  CHECK_FALSE(is_active(*find_term("rolling", "constant_torque"), p));
  CHECK_NOTHROW(check_combination(p, "'a'-'b'"));
}

TEST_CASE("registry: a slot's selector offers every model registered in that slot", "[dem][terms][registry]") {
  for (const char* slot : {"normal", "rolling"}) {
    const InteractionParam* sel = find_param(std::string(slot) + "_model");
    REQUIRE(sel);
    CHECK(sel->term == nullptr);
    for (const TermInfo& t : registry()) {
      if (std::string(t.slot) != slot) continue;
      double v = 0;
      INFO(t.slot << ":" << t.model);
      CHECK(sel->spec->parse_choice(t.model, v));
    }
  }
  // hertz is the normal slot's default; each plug-in normal term is a choice of its selector, and
  // the value it parses to selects it
  InteractionParams p;
  CHECK(is_active(*find_term("normal", "hertz"), p));
  CHECK(normal_plugin(p.normal_model) == nullptr);
  for (const TermInfo& t : registry()) {
    if (!t.hooks || std::string(t.slot) != "normal") continue;
    InteractionParams q;
    select_model(q, "normal", t.model);
    INFO(t.model);
    CHECK(normal_plugin(q.normal_model) == &t);
    CHECK(is_active(t, q));
    CHECK_FALSE(is_active(*find_term("normal", "hertz"), q));
  }
  CHECK_THROWS_WITH(select_model(p, "normal", "no_such_model"), Catch::Contains("no model 'no_such_model' for the normal slot"));
  CHECK_FALSE(valid_normal_model(-1));
}
