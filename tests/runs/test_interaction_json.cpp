// runs/interaction_json.hpp: an interaction's parameters as JSON from the terms' registry.
#include <catch2/catch.hpp>

#include "dem/material.hpp"
#include "runs/interaction_json.hpp"

namespace {
constexpr const char* kAlways[] = {"restitution", "static_friction", "surface_energy", "bond_normal_stiffness"};
}

TEST_CASE("interaction_json writes the writer's keys always and any other only off its default", "[runs]") {
  dem::InteractionParams p;   // every key at its default
  const nlohmann::json plain = trench::interaction_json(p, {kAlways, false});
  CHECK(plain == nlohmann::json{{"restitution", p.restitution}, {"static_friction", p.static_friction},
                                {"surface_energy", p.surface_energy}});   // the bond is off: no bond object

  p.rolling_damping = 0.7;                                   // a key no writer lists
  p.rolling_model = dem::RollingModel::ElasticPlastic;       // a choice, by its name
  const nlohmann::json more = trench::interaction_json(p, {kAlways, true});
  CHECK(more["rolling_damping"] == 0.7);
  CHECK(more["rolling_model"] == "elastic_plastic");
  CHECK(more.contains("surface_energy_J_m2"));   // with units
  CHECK(!more.contains("normal_model"));         // at its default and not listed

  dem::InteractionParams ref = p;                // compared with a reference instead of the defaults
  CHECK(!trench::interaction_json(p, {kAlways, false}, &ref).contains("rolling_damping"));
}

TEST_CASE("interaction_json puts a switched term's keys in its object while it is on", "[runs]") {
  dem::InteractionParams p;
  p.bond.enabled = true;
  p.bond.normal_stiffness = 1e8;
  p.bond.break_on_separation = false;   // off its default (true): written
  const nlohmann::json j = trench::interaction_json(p, {kAlways, true});
  REQUIRE(j.contains("bond"));
  CHECK(j["bond"]["normal_stiffness_N_m3"] == 1e8);
  CHECK(j["bond"]["break_on_separation"] == false);
  CHECK(!j["bond"].contains("stiffness_spread"));   // at its default and not listed
  CHECK(!j.contains("bond_normal_stiffness"));
}
