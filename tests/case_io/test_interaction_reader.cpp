// The one interaction reader (case_io/interaction_reader.hpp), driven by the terms' declarations.
#include <catch2/catch.hpp>

#include <string>

#include "case_io/interaction_reader.hpp"

using trench::cases::CaseError;
using trench::cases::InteractionReading;
using trench::cases::TableReader;

namespace {

// Reads the text's table as one interaction; "" or the refusal's message.
std::string read(const std::string& text, dem::InteractionParams& p, const InteractionReading& how = {}) {
  try {
    const toml::table t = toml::parse(std::string_view(text), std::string_view("pair.toml"));
    TableReader r(t, "pair.toml", "interactions.0");
    trench::cases::read_interaction(r, p, how, "'a'-'b'");
    r.finish();
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

std::string entry_error(const std::string& text) {
  dem::InteractionParams p;
  return read(text, p);
}

const InteractionReading kLayer{InteractionReading::Mode::Overrides, "", true};
const InteractionReading kSteel{InteractionReading::Mode::Overrides, "steel_", false};

}  // namespace

TEST_CASE("interaction reader: an entry takes the declared defaults and needs restitution", "[case_io][interaction]") {
  dem::InteractionParams p;
  p.static_friction = 99;   // an entry starts from the caller's values; unset keys keep them
  REQUIRE(read("restitution = 0.4\n", p).empty());
  CHECK(p.restitution == 0.4);
  CHECK(p.static_friction == 99);
  const dem::InteractionParams d;
  dem::InteractionParams q;
  REQUIRE(read("restitution = 0.5\n", q).empty());
  CHECK(q.rolling_model == d.rolling_model);
  CHECK(q.damping_rule == d.damping_rule);
  CHECK_FALSE(q.bond.enabled);
  CHECK(entry_error("static_friction = 0.3\n") == "pair.toml:1:1: [interactions.0] key 'restitution': expected a number (missing)");
}

TEST_CASE("interaction reader: every key of an entry is read and checked", "[case_io][interaction]") {
  dem::InteractionParams p;
  REQUIRE(read("restitution = 0.3\nstatic_friction = 0.7\nrolling_friction = 0.2\nrolling_model = \"epsd\"\n"
               "rolling_damping = 0.4\nsurface_energy = 0.05\ndamping_model = \"edem\"\n",
               p)
              .empty());
  CHECK(p.static_friction == 0.7);
  CHECK(p.rolling_friction == 0.2);
  CHECK(p.rolling_model == dem::RollingModel::ElasticPlastic);
  CHECK(p.rolling_damping == 0.4);
  CHECK(p.surface_energy == 0.05);
  CHECK(p.damping_rule == dem::DampingRule::Edem);

  using Catch::Contains;
  CHECK_THAT(entry_error("restitution = 1.5\n"),
             Contains("pair.toml:1:") && Contains("'restitution': expected a coefficient of restitution in (0, 1] (got 1.5)"));
  CHECK_THAT(entry_error("restitution = nan\n"), Contains("'restitution': expected a finite number"));
  CHECK_THAT(entry_error("restitution = \"high\"\n"), Contains("'restitution': expected a number"));
  CHECK_THAT(entry_error("restitution = 0.5\nstatic_friction = -0.1\n"),
             Contains("pair.toml:2:") && Contains("'static_friction': expected a number >= 0"));
  CHECK_THAT(entry_error("restitution = 0.5\nrolling_model = \"sticky\"\n"),
             Contains("'rolling_model': expected \"none\", \"constant_torque\" or \"elastic_plastic\""));
  CHECK_THAT(entry_error("restitution = 0.5\ndamping_model = 3\n"), Contains("'damping_model': expected a string"));
  CHECK_THAT(entry_error("restitution = 0.5\nfriction = 0.5\n"), Contains("pair.toml:2:") && Contains("unknown key 'friction'"));
}

TEST_CASE("interaction reader: an entry's bond is on where its required keys are given", "[case_io][interaction]") {
  const std::string bond = "restitution = 0.5\nbond_normal_stiffness = 1e8\nbond_shear_stiffness = 5e7\n"
                           "bond_normal_strength = 1e6\nbond_shear_strength = 2e6\n";
  dem::InteractionParams p;
  REQUIRE(read(bond + "bond_stiffness_spread = 0.2\n", p).empty());
  CHECK(p.bond.enabled);
  CHECK(p.bond.shear_strength == 2e6);
  CHECK(p.bond.stiffness_spread == 0.2);
  CHECK(p.bond.disk_scale == 1.0);
  CHECK(p.bond.break_on_separation);
  using Catch::Contains;
  CHECK_THAT(entry_error("restitution = 0.5\nbond_normal_stiffness = 1e8\n"),
             Contains("'bond_shear_stiffness': expected a number (missing)"));
  CHECK_THAT(entry_error(bond + "bond_strength_spread = 1.0\n"), Contains("'bond_strength_spread': expected a fraction in [0, 1)"));
  CHECK_THAT(entry_error(bond + "bond_contact_radius_factor = 0.9\n"),
             Contains("'bond_contact_radius_factor': expected a factor >= 1"));
  CHECK_THAT(entry_error("restitution = 0.5\nbond_normal_stiffness = -1e8\nbond_shear_stiffness = 5e7\n"
                         "bond_normal_strength = 1e6\nbond_shear_strength = 2e6\n"),
             Contains("pair.toml:2:") && Contains("'bond_normal_stiffness': expected a number > 0 (got -1"));
  CHECK_THAT(entry_error("restitution = 0.5\nbond_disk_scale = 2\n"), Contains("unknown key 'bond_disk_scale'"));   // no bond
  CHECK_THAT(entry_error(bond + "bond = true\n"), Contains("unknown key 'bond'"));   // an entry's bond has no switch
}

TEST_CASE("interaction reader: overrides keep the values they do not set", "[case_io][interaction]") {
  dem::InteractionParams p;
  p.restitution = 0.2;
  p.static_friction = 0.6;
  p.bond.enabled = true;
  p.bond.normal_stiffness = p.bond.shear_stiffness = p.bond.normal_strength = p.bond.shear_strength = 3.0;
  REQUIRE(read("static_friction = 0.1\nbond_shear_strength = 4.0\n", p, kLayer).empty());
  CHECK(p.restitution == 0.2);   // not required where values are overridden
  CHECK(p.static_friction == 0.1);
  CHECK(p.bond.enabled);
  CHECK(p.bond.normal_strength == 3.0);
  CHECK(p.bond.shear_strength == 4.0);
  REQUIRE(read("bond = false\n", p, kLayer).empty());
  CHECK_FALSE(p.bond.enabled);
  CHECK_THAT(read("bond = \"yes\"\n", p, kLayer), Catch::Contains("'bond': expected true or false"));
  // switched on without values: refused on the first key it needs, not given a made-up one
  dem::InteractionParams none;
  CHECK_THAT(read("bond = true\n", none, kLayer),
             Catch::Contains("'bond_normal_stiffness': expected a number > 0 (bond = true needs it) (missing)"));
}

TEST_CASE("interaction reader: a prefix reads the soil-steel pair's keys, without a bond", "[case_io][interaction]") {
  dem::InteractionParams p;
  REQUIRE(read("steel_restitution = 0.35\nsteel_rolling_model = \"none\"\n", p, kSteel).empty());
  CHECK(p.restitution == 0.35);
  CHECK(p.rolling_model == dem::RollingModel::None);
  CHECK_THAT(read("steel_restitution = 0\n", p, kSteel),
             Catch::Contains("'steel_restitution': expected a coefficient of restitution in (0, 1]"));
  CHECK_THAT(read("restitution = 0.5\n", p, kSteel), Catch::Contains("unknown key 'restitution'"));
  CHECK_THAT(read("bond = true\n", p, kSteel), Catch::Contains("unknown key 'bond'"));
  CHECK_THAT(read("steel_bond_disk_scale = 1\n", p, kSteel), Catch::Contains("unknown key 'steel_bond_disk_scale'"));
}

