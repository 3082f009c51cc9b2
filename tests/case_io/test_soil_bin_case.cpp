// The [soil_bin] case section: paper defaults, overrides, strict keys with file:line messages.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "case_io/soil_bin_case.hpp"

namespace fs = std::filesystem;
using trench::cases::CaseError;

namespace {
std::string write_case(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("soil_bin_case_" + std::to_string(::getpid()) + "_" + name + ".toml");
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST_CASE("soil bin case: the shipped cases read and validate", "[soil_bin]") {
  for (const char* f : {"cases/soil_bin_small.toml", "cases/soil_bin_default.toml"}) {
    INFO(f);
    trench::cases::SoilBinCase c;
    REQUIRE_NOTHROW(trench::cases::load_soil_bin_case(std::string(TRENCH_SOURCE_DIR) + "/" + f, c));
    REQUIRE(c.spec.layers.size() == 3);
    CHECK(c.spec.layers[0].soil_soil.surface_energy == Approx(9.981));
    CHECK(c.spec.layers[2].soil_soil.bond.shear_strength == Approx(6.601e7));
    CHECK(c.spec.layers.back().bottom == Approx(c.spec.depth));
  }
  trench::cases::SoilBinCase d;
  trench::cases::load_soil_bin_case(std::string(TRENCH_SOURCE_DIR) + "/cases/soil_bin_default.toml", d);
  CHECK(d.spec.mean_diameter() == Approx(0.014));
  CHECK(d.spec.std_diameter() == Approx(0.0014));   // scaled with the coarse grain
}

TEST_CASE("soil bin case: overrides per layer and per cross-layer pair", "[soil_bin]") {
  const std::string p = write_case("over", R"([soil_bin]
depth = 0.21
seed = 5
[[soil_bin.layers]]
name = "surface"
surface_energy = 3.5
steel_static_friction = 0.25
[[soil_bin.layers]]
name = "middle"
bond_normal_strength = 1e6
[[soil_bin.layers]]
name = "deep"
shear_modulus = 2e7
[[soil_bin.cross_layers]]
a = "middle"
b = "deep"
static_friction = 0.7
)");
  trench::cases::SoilBinCase c;
  trench::cases::load_soil_bin_case(p, c);
  CHECK(c.spec.seed == 5);
  CHECK(c.spec.layers[0].soil_soil.surface_energy == 3.5);
  CHECK(c.spec.layers[0].soil_steel.static_friction == 0.25);
  CHECK(c.spec.layers[0].soil_soil.rolling_friction == Approx(0.2));   // untouched: Table 7
  CHECK(c.spec.layers[1].soil_soil.bond.normal_strength == 1e6);
  CHECK(c.spec.layers[2].soil.shear_modulus == 2e7);
  REQUIRE(c.spec.cross.size() == 1);
  CHECK(c.spec.cross[0].params.static_friction == 0.7);
  // the rest of the pair is the mixing rule of the (overridden) layers
  CHECK(c.spec.cross[0].params.bond.normal_strength == Approx(std::min(1e6, 1.468e7)));
  fs::remove(p);
}

TEST_CASE("soil bin case: malformed sections name the key and the line", "[soil_bin]") {
  struct Bad {
    const char* text;
    const char* key;
    const char* line;
  };
  const Bad cases[] = {
      {"[soil_bin]\nlength = 1.2\nwidht = 0.6\n", "'widht'", ":3:"},                        // unknown key
      {"[soil_bin]\nlength = -1.0\n", "'length'", ":2:"},                                    // bad value
      {"[soil_bin]\nseed = \"one\"\n", "'seed'", ":2:"},                                     // wrong type
      {"[soil_bin]\ndepth = 0.3\n", "'depth'", ":2:"},                                       // layers do not reach
      {"[soil_bin]\n[[soil_bin.layers]]\nname = \"surface\"\nbottom = 0.05\n"
       "[[soil_bin.layers]]\nname = \"middle\"\ntop = 0.06\nbottom = 0.21\n", "'top'", ":7:"},   // gap
      {"[soil_bin]\n[[soil_bin.layers]]\nname = \"surface\"\nrestitution = 1.5\n"
       "bottom = 0.21\n", "'restitution'", ":4:"},
      {"[soil_bin]\n[[soil_bin.layers]]\nname = \"topsoil\"\nbottom = 0.21\n", "'based_on'", ":"},
      {"[soil_bin]\n[[soil_bin.cross_layers]]\na = \"surface\"\nb = \"bedrock\"\n", "'b'", ":4:"},
      {"[soil_bin]\n[soil_bin.steel]\ndensity = 7850.0\ncolour = \"grey\"\n", "'colour'", ":4:"},
      {"[soil_bin]\n[output]\nx = 1\n", "'output'", ":"},
      {"[soil_bin]\nsettle_gravity_factor = 0.5\n", "'settle_gravity_factor'", ":2:"},      // below 1 g
      {"[soil_bin]\nsettle_surface_energy_factor = -1.0\n", "'settle_surface_energy_factor'", ":2:"},
      {"[soil_bin]\nsides = \"open\"\n", "'sides'", ":2:"},                                        // walls or periodic
      {"[soil_bin]\nsides = true\n", "'sides'", ":2:"},
  };
  int k = 0;
  for (const Bad& b : cases) {
    const std::string p = write_case("bad" + std::to_string(k++), b.text);
    INFO(b.text);
    trench::cases::SoilBinCase c;
    CHECK_THROWS_WITH(trench::cases::load_soil_bin_case(p, c),
                      Catch::Contains(b.key) && Catch::Contains(p + b.line));
    fs::remove(p);
  }
}

TEST_CASE("soil bin case: the report JSON carries the per-layer numbers and the choices", "[soil_bin]") {
  dem::SoilBinSpec s = dem::SoilBinSpec::paper_defaults();
  dem::SoilBinReport r;
  r.particles = 10;
  r.layers = {{"surface", "soil_surface", 0, 0.06, 6.43, 4, 1.0, 2.0, 0.3, 3.1, 0},
              {"middle", "soil_middle", 0.06, 0.15, 12.19, 3, 1.0, 2.0, 0.3, 3.2, 0},
              {"deep", "soil_deep", 0.15, 0.21, 11.28, 3, 1.0, 2.0, 0.3, 3.3, 1}};
  const nlohmann::json j = trench::cases::soil_bin_report_json(s, r);
  CHECK(j["layers"].size() == 3);
  CHECK(j["layers"][2]["bonds_broken"] == 1);
  CHECK(j["layers"][1]["moisture_percent"] == Approx(12.19));
  CHECK(j["layers"][0]["shear_modulus_Pa"] == Approx(1e7));
  CHECK(j["cross_layers"].size() == 3);
  CHECK(j["cross_layers"][0]["source"] == "mixed");
  CHECK(j["choices"]["soil_elastic"].get<std::string>().find("G = 1e7") != std::string::npos);
}

TEST_CASE("soil bin case: the settling procedure keys", "[soil_bin]") {
  {   // defaults: cohesion and rolling friction off while settling, half the friction, 1 g
    const std::string p = write_case("settle_default", "[soil_bin]\n");
    trench::cases::SoilBinCase c;
    trench::cases::load_soil_bin_case(p, c);
    CHECK(c.spec.settle_surface_energy_factor == 0.0);
    CHECK(c.spec.settle_friction_factor == 0.5);
    CHECK(c.spec.settle_rolling_friction_factor == 0.0);
    CHECK(c.spec.settle_gravity_factor == 1.0);
    fs::remove(p);
  }
  const std::string p = write_case("settle", R"([soil_bin]
settle_surface_energy_factor = 0.25
settle_friction_factor = 0.5
settle_rolling_friction_factor = 0.1
settle_gravity_factor = 3.0
)");
  trench::cases::SoilBinCase c;
  trench::cases::load_soil_bin_case(p, c);
  CHECK(c.spec.settle_surface_energy_factor == 0.25);
  CHECK(c.spec.settle_friction_factor == 0.5);
  CHECK(c.spec.settle_rolling_friction_factor == 0.1);
  CHECK(c.spec.settle_gravity_factor == 3.0);
  // generation settings: informational lines of the state file's summary (a bin built with other
  // settling loads into the same case physics)
  const std::string sum = dem::soil_bin_spec_summary(c.spec);
  CHECK(sum.find("gen.settle_friction_factor = 0.5") != std::string::npos);
  CHECK(sum.find("\nsettle_") == std::string::npos);
  // and the report says how the bed was settled
  dem::SoilBinReport r;
  r.layers.resize(3);
  const nlohmann::json j = trench::cases::soil_bin_report_json(c.spec, r);
  CHECK(j["settling"]["procedure"]["rolling_friction_factor"] == Approx(0.1));
  CHECK(j["settling"]["procedure"]["gravity_factor"] == Approx(3.0));
  CHECK(j["layers"][0].contains("solid_fraction_interior"));
  CHECK(j["choices"]["bulk_density_note"].get<std::string>().find("particle density") != std::string::npos);
  fs::remove(p);
}

TEST_CASE("soil bin case: the sides are walls by default, or periodic", "[soil_bin][periodic]") {
  const std::string d = write_case("sides_default", "[soil_bin]\n");
  trench::cases::SoilBinCase a;
  trench::cases::load_soil_bin_case(d, a);
  CHECK_FALSE(a.spec.periodic_sides);
  CHECK(dem::soil_bin_spec_summary(a.spec).find("sides") == std::string::npos);   // older state files stay valid
  const std::string p = write_case("sides_periodic", "[soil_bin]\nsides = \"periodic\"\n");
  trench::cases::SoilBinCase b;
  trench::cases::load_soil_bin_case(p, b);
  CHECK(b.spec.periodic_sides);
  // a state built with walls does not load into a periodic case: the summary differs
  CHECK(dem::soil_bin_spec_summary(b.spec).find("sides = periodic") != std::string::npos);
  fs::remove(d);
  fs::remove(p);
}
