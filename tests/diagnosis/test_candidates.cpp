// The registered effects as candidates of the diagnosis (diagnosis/candidates.hpp,
// default_candidates): every field of every spec, and what each `place` step does with a
// located mismatch, for recordings with and without a speed column, with and without bonds,
// with `only` and with layers that the tool does or does not reach. The values are the ones the
// table at the top of candidates.hpp states; `candidate_dump` writes them all as text so that a
// refactor can be shown to give the same candidates (DIAG_PRINT=1 prints the dump).
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "diagnosis/candidates.hpp"
#include "diagnosis/effects.hpp"

using namespace diagnosis;

namespace {

Recording recording(bool speed_column, double speed_ratio) {
  Recording rec;
  rec.conditions.name = "candidates";
  rec.conditions.depth = 0.18;
  rec.conditions.nominal_speed = 1.5;
  rec.conditions.bin_length = 1.0;
  rec.conditions.zone_x0 = 0.2;
  rec.conditions.zone_x1 = 0.8;
  rec.conditions.stations = {0.5};
  for (int k = 0; k <= 100; ++k) {
    const double x = 0.01 * k;
    rec.force.x.push_back(x);
    rec.force.t.push_back(x / 1.5);
    rec.force.fx.push_back(100);
    rec.force.fz.push_back(10);
  }
  if (speed_column) {
    rec.force.speed = std::vector<double>(rec.force.x.size(), 1.5 * speed_ratio);
    // outside the data zone the speed does not count
    (*rec.force.speed)[0] = 9.0;
  }
  return rec;
}

Region region(double from, double to, double mean, double z) {
  Region r;
  r.from = from;
  r.to = to;
  r.mean_residual = mean;
  r.z = z;
  return r;
}

std::string dump_one(const CandidateSpec& c) {
  std::ostringstream os;
  os.precision(17);
  os << c.effect << " | " << c.describe << " | " << c.magnitude << " [" << c.unit << "] none " << c.none << " probe "
     << c.probe << " bounds " << c.lower << " " << c.upper << " | fixed";
  for (const auto& [k, v] : c.fixed) os << " " << k << "=" << v;
  os << " | evidence '" << c.evidence << "'";
  if (c.place) {
    // three located situations: none, a short strong positive region, a negative region over the whole zone
    std::vector<Located> Ls(4);
    Ls[1].force.regions = {region(0.3, 0.4, 25.0, 4.0), region(0.5, 0.6, -30.0, -6.0)};
    Ls[2].force.regions = {region(0.2, 0.8, -40.0, -5.0)};
    Ls[3].force.regions = {region(0.45, 0.55, 12.0, 3.5)};
    for (const Located& L : Ls) {
      std::map<std::string, double> fixed = c.fixed;
      double probe = c.probe;
      const std::string why = c.place(L, fixed, probe);
      os << " | place: '" << why << "' probe " << probe;
      for (const auto& [k, v] : fixed) os << " " << k << "=" << v;
    }
  }
  return os.str();
}

}  // namespace

// Every candidate spec default_candidates gives in a set of situations, one line each.
std::string candidate_dump() {
  std::ostringstream os;
  struct Case {
    std::string what;
    bool speed;
    double ratio;
    CandidateOptions opt;
  };
  std::vector<Case> cases;
  {
    Case c{"three layers, speed column 0.8x", true, 0.8, {}};
    c.opt.layer_bottoms = {0.1, 0.25, 0.6};
    cases.push_back(c);
  }
  {
    Case c{"layers the tool passes, no speed column, no bonds", false, 1.0, {}};
    c.opt.tool_depth = 0.05;
    c.opt.layer_bottoms = {0.02, 0.04, 0.06};
    c.opt.bonds = false;
    cases.push_back(c);
  }
  {
    Case c{"no layers, speed column at the nominal speed", true, 1.0, {}};
    cases.push_back(c);
  }
  {
    Case c{"speed 1.0005x (below the 1e-3 threshold), only patch and recorded_speed and a name that is no effect", true,
           1.0005, {}};
    c.opt.only = {"recorded_speed", "patch", "wet_spot"};
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    std::vector<std::string> skipped;
    const auto cands = default_candidates(recording(c.speed, c.ratio), c.opt, &skipped);
    os << "## " << c.what << "\n";
    for (const auto& s : cands) os << dump_one(s) << "\n";
    os << "skipped:";
    for (const auto& s : skipped) os << " " << s;
    os << "\n";
  }
  return os.str();
}

TEST_CASE("candidates: every registered effect's candidate spec", "[diagnosis][candidates]") {
  CandidateOptions opt;
  opt.layer_bottoms = {0.1, 0.25, 0.6};
  std::vector<std::string> skipped;
  const auto c = default_candidates(recording(true, 0.8), opt, &skipped);
  CHECK(skipped.empty());
  REQUIRE(c.size() == 7);
  // the order the diagnosis screens them in (and the report lists them in)
  const std::vector<std::string> order = {"adhesion", "hard_pan", "patch", "stratification", "rolling_resistance",
                                          "recorded_speed", "bond_spread"};
  for (std::size_t k = 0; k < c.size(); ++k) CHECK(c[k].effect == order[k]);
  auto get = [&](const std::string& n) -> const CandidateSpec& {
    for (const auto& s : c)
      if (s.effect == n) return s;
    FAIL("no candidate " << n);
    return c.front();
  };
  // magnitude, none, probe, bounds and unit: the effect's own parameter
  for (const auto& s : c) {
    const EffectDef* d = find_effect(s.effect);
    REQUIRE(d);
    const EffectParam* p = find_param(*d, s.magnitude);
    REQUIRE(p);
    CHECK(s.lower == p->lo);
    CHECK(s.upper == p->hi);
    CHECK(s.unit == p->unit);
    CHECK(s.probe >= s.lower);
    CHECK(s.probe <= s.upper);
    CHECK(!s.describe.empty());
  }
  CHECK(get("adhesion").magnitude == "surface_energy");
  CHECK(get("adhesion").none == 0);
  CHECK(get("adhesion").probe == 5);
  CHECK(get("hard_pan").magnitude == "strength_factor");
  CHECK(get("hard_pan").probe == 3);
  // the deepest layer the tool reaches: [0.1, 0.25) for a tool at 0.18 m
  CHECK(get("hard_pan").fixed.at("top") == 0.1);
  CHECK(get("hard_pan").fixed.at("bottom") == 0.25);
  CHECK(get("hard_pan").fixed.at("friction_factor") == 1.0);
  CHECK(get("patch").fixed.at("depth") == 2.0);
  CHECK(get("stratification").magnitude == "contrast");
  CHECK(get("stratification").none == 1);
  CHECK(get("stratification").probe == 0);
  CHECK(get("rolling_resistance").probe == 1.5);
  CHECK(get("recorded_speed").probe == Approx(0.8));
  CHECK_THAT(get("recorded_speed").evidence, Catch::Contains("0.8 x the nominal"));
  CHECK(get("bond_spread").fixed.at("seed") == 1.0);
  CHECK(get("bond_spread").probe == 0.5);
  CHECK(!get("bond_spread").place);

  // patch: placed on the strongest draft region, probe on its side
  Located L;
  L.force.regions = {region(0.3, 0.4, 25.0, 4.0), region(0.5, 0.6, -30.0, -6.0)};
  std::map<std::string, double> fixed;
  double probe = 0;
  CHECK(get("patch").place(L, fixed, probe).empty());
  CHECK(fixed.at("x0") == 0.5);
  CHECK(fixed.at("x1") == 0.6);
  CHECK(probe == 0.5);
  L.force.regions = {region(0.2, 0.8, 40.0, 5.0)};
  CHECK_THAT(get("patch").place(L, fixed, probe), Catch::Contains("whole data zone"));
  CHECK_THAT(get("patch").place(Located{}, fixed, probe), Catch::Contains("no draft region"));
}

TEST_CASE("candidates: without bonds, without a speed column, and `only`", "[diagnosis][candidates]") {
  CandidateOptions opt;
  opt.bonds = false;
  const auto c = default_candidates(recording(false, 1.0), opt);
  std::map<std::string, double> fixed;
  double probe = 0;
  for (const auto& s : c) {
    if (s.effect == "bond_spread") CHECK_THAT(s.place(Located{}, fixed, probe), Catch::Contains("forms no bonds"));
    if (s.effect == "recorded_speed") {
      CHECK(s.evidence.empty());
      CHECK_THAT(s.place(Located{}, fixed, probe), Catch::Contains("no speed column"));
    }
  }
  opt.only = {"patch", "adhesion", "no_such_effect"};
  std::vector<std::string> skipped;
  const auto o = default_candidates(recording(false, 1.0), opt, &skipped);
  REQUIRE(o.size() == 2);
  CHECK(o[0].effect == "adhesion");
  CHECK(o[1].effect == "patch");
  if (std::getenv("DIAG_PRINT")) std::fputs(candidate_dump().c_str(), stdout);
}
