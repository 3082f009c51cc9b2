// The diagnosis loop (diagnosis/diagnose.hpp) on a closed-form toy trench: a smooth draft along
// travel and a trench-and-ridges profile, with four toy "effects" whose signatures differ (a
// local step in draft, a uniform draft increase, higher ridges with a little more draft, a draft
// increase proportional to a depth weight). Recordings are the toy with hidden effects plus AR(1)
// force noise, white profile noise and a small deterministic "other bin" wiggle the model does
// not have. The loop must name the hidden effects and no others, fit their magnitudes within
// 25 %, halve the held-out systematic residual (and, on this toy, the raw RMS too), accept
// nothing on recordings without an effect, and report a mismatch outside the library (a tool
// running shallower than stated) as located but unexplained, fitting nothing to it. What the
// real effects do to a DEM trench is tested with the effects themselves; this checks the
// statistics and the decisions.
#include "diagnosis/diagnose.hpp"
#include "diagnosis/candidates.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <map>
#include <set>
#include <sstream>

using namespace diagnosis;

namespace {

constexpr double kPi = 3.14159265358979323846;

// dfac: the tool's depth over the stated one (1: as stated). The draft's level goes with the
// depth squared (a passive earth force), its failure cycle's amplitude and length with the depth,
// the trench bottom with the depth: a tool running shallower than the recording states is a
// mismatch no candidate of the toy library describes.
double base_draft(double x, double dfac = 1) {
  return 1000.0 * dfac * dfac + 120.0 * dfac * std::sin(2 * kPi * x / (0.5 * dfac)) + 60.0 * x;
}
double base_surface(double y, double ridge, double dfac = 1) {
  const double ay = std::abs(y);
  if (ay < 0.12) return -0.15 * dfac;
  return ridge * std::exp(-std::pow((ay - 0.19) / 0.045, 2));
}

double param(const EffectSetting& e, const std::string& k, double def) {
  auto it = e.params.find(k);
  return it == e.params.end() ? def : it->second;
}

// The toy model: effects act multiplicatively / additively as their names say.
SimResult toy(const std::vector<EffectSetting>& effects, double wiggle = 0) {
  SimResult r;
  double ridge = 0.05, uniform = 0, deep_factor = 1;
  double px0 = 0, px1 = 0, pfac = 1, dfac = 1;
  for (const auto& e : effects) {
    if (e.name == "shallower_tool") dfac = param(e, "depth_factor", 1);   // never a candidate
    if (e.name == "adhesion") uniform += 40.0 * param(e, "gamma", 0);          // N per J/m^2
    if (e.name == "rolling") ridge *= param(e, "factor", 1);
    if (e.name == "hard_pan") deep_factor = param(e, "factor", 1);
    if (e.name == "patch") {
      px0 = param(e, "x0", 0);
      px1 = param(e, "x1", 0);
      pfac = param(e, "factor", 1);
    }
  }
  double rolling_draft = 0;
  for (const auto& e : effects)
    if (e.name == "rolling") rolling_draft = 150.0 * (param(e, "factor", 1) - 1);
  for (int k = 0; k <= 1000; ++k) {
    const double x = 0.001 * k;
    double f = base_draft(x, dfac);
    f = 0.7 * f + 0.3 * f * deep_factor;          // the deep layer carries 30 % of the draft
    f += uniform + rolling_draft;
    if (x >= px0 && x <= px1) f *= pfac;
    f += wiggle * std::sin(2 * kPi * x / 0.07);
    r.force.x.push_back(x);
    r.force.fx.push_back(f);
    r.force.fz.push_back(0.2 * f);
  }
  for (double sx : {0.3, 0.42, 0.55, 0.68}) {
    StationProfile p;
    p.station_x = sx;
    for (int k = -30; k <= 30; ++k) {
      const double y = 0.01 * k;
      p.y.push_back(y);
      p.z.push_back(base_surface(y, ridge, dfac) + 0.2 * wiggle * 1e-5 * std::cos(2 * kPi * y / 0.13));
    }
    r.profiles.push_back(p);
  }
  r.layer_draft = {{"surface", 300}, {"middle", 400}, {"deep", 300 * deep_factor}};
  return r;
}

Recording record(const std::vector<EffectSetting>& hidden, std::uint64_t seed, double sd_force = 30, double sd_mm = 2) {
  SimResult t = toy(hidden, 8.0);
  Recording rec;
  rec.conditions.name = "toy";
  rec.conditions.depth = 0.18;
  rec.conditions.nominal_speed = 1.389;
  rec.conditions.bin_length = 1.0;
  rec.conditions.zone_x0 = 0.2;
  rec.conditions.zone_x1 = 0.8;
  rec.conditions.stations = {0.3, 0.42, 0.55, 0.68};
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  double e = N(g);
  const double rho = 0.5;
  for (std::size_t k = 0; k < t.force.x.size(); ++k) {
    e = rho * e + std::sqrt(1 - rho * rho) * N(g);
    rec.force.x.push_back(t.force.x[k]);
    rec.force.t.push_back(t.force.x[k] / 1.389);
    rec.force.fx.push_back(t.force.fx[k] + sd_force * e);
    rec.force.fz.push_back(t.force.fz[k] + sd_force * N(g));
  }
  for (auto p : t.profiles) {
    for (double& z : p.z) z += 1e-3 * sd_mm * N(g);
    rec.profiles.push_back(p);
  }
  validate_recording(rec);
  return rec;
}

// like_library: the patch is rejected when its located region covers 90 % of the data zone or
// more, as the registered patch candidate does (diagnosis/effects/patch.cpp); otherwise a patch
// over the whole zone is a uniform draft factor, the same model as the toy's hard pan.
std::vector<CandidateSpec> candidates(bool like_library = false) {
  std::vector<CandidateSpec> c(4);
  c[0] = {"adhesion", "soil-tool adhesion", "gamma", "J/m^2", 0, 2, 0, 20, {}, {}, {}};
  c[1] = {"rolling", "higher rolling resistance", "factor", "-", 1, 1.5, 0.3, 4, {}, {}, {}};
  c[2] = {"hard_pan", "a hard pan in the deep layer", "factor", "-", 1, 2, 0.2, 6, {}, {}, {}};
  c[3] = {"patch", "an along-track patch", "factor", "-", 1, 1.3, 0.3, 3, {}, {}, {}};
  c[3].place = [like_library](const Located& L, std::map<std::string, double>& fixed, double& probe) {
    const Region* best = nullptr;
    for (const Region& r : L.force.regions)
      if (!best || std::abs(r.z) > std::abs(best->z)) best = &r;
    if (!best) return std::string("no draft region located");
    if (like_library && best->to - best->from >= 0.9 * 0.6) return std::string("the draft differs over the whole data zone");
    fixed["x0"] = best->from;
    fixed["x1"] = best->to;
    probe = best->mean_residual > 0 ? 1.3 : 0.7;
    return std::string();
  };
  return c;
}

std::vector<std::string> names(const Diagnosis& d) {
  std::vector<std::string> n;
  for (const auto& a : d.accepted) n.push_back(a.setting.name);
  std::sort(n.begin(), n.end());
  return n;
}

}  // namespace

TEST_CASE("diagnose: no effect hidden -> nothing accepted", "[diagnosis][diagnose]") {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Recording rec = record({}, seed);
    int sims = 0;
    Simulator sim = [&](const std::vector<EffectSetting>& e) { ++sims; return toy(e); };
    const Diagnosis d = diagnose(rec, sim, candidates());
    INFO(diagnosis_report_md(rec, d));
    CHECK(d.accepted.empty());
    CHECK(d.simulations == sims);
    // noise alone: the held-out block means are consistent with their noise
    CHECK(d.fit_before.sys_held.p_noise > 0.01);
  }
}

TEST_CASE("diagnose: a mismatch outside the library is located and reported unexplained, nothing fitted to it",
          "[diagnosis][diagnose]") {
  // the tool ran 15 % shallower than the recording states: the draft level falls by 28 %, its
  // failure cycle shortens, the trench bottom rises by 22 mm. No candidate changes the cycle's
  // length or the trench bottom; a weaker deep layer (hard_pan < 1) or a weak patch would move
  // the draft toward the recording, and must not be taken for the explanation.
  for (std::uint64_t seed : {41u, 42u, 43u}) {
    const std::vector<EffectSetting> hidden = {{"shallower_tool", {{"depth_factor", 0.85}}}};
    const Recording rec = record(hidden, seed);
    Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(e); };
    const Diagnosis d = diagnose(rec, sim, candidates());
    const std::string md = diagnosis_report_md(rec, d);
    INFO(md);
    if (std::getenv("DIAG_PRINT")) std::printf("%s\n", md.c_str());
    CHECK(!d.located_base.force.regions.empty());
    CHECK(!d.located_base.profile.regions.empty());
    CHECK(d.accepted.empty());
    // located, and said to be unexplained: where, sign and size, each candidate and why
    REQUIRE(!d.unexplained.force.regions.empty());
    CHECK(!d.unexplained.profile.regions.empty());
    CHECK_THAT(md, Catch::Contains("## Located but unexplained"));
    CHECK_THAT(diagnosis_verdict(d), Catch::Contains("located but unexplained"));
    CHECK_THAT(diagnosis_verdict(d), Catch::Contains("nothing is accepted"));
    bool trench_bottom = false;
    for (const Region& r : d.unexplained.profile.regions)
      trench_bottom = trench_bottom || (r.mean_residual > 0.01 && r.from < 0 && r.to > 0);   // higher in the recording
    CHECK(trench_bottom);
    CHECK_THAT(md, Catch::Contains("mm higher in the recording between y ="));
    std::set<std::string> tried;
    for (const auto& r : d.rejected) tried.insert(r.effect);
    CHECK(tried == std::set<std::string>{"adhesion", "rolling", "hard_pan", "patch"});
    const std::string js = diagnosis_json(rec, d);
    CHECK_THAT(js, Catch::Contains("\"unexplained_mismatches\""));
  }
}

TEST_CASE("diagnose: a hidden along-track patch is located, named and fitted", "[diagnosis][diagnose]") {
  // +25 % draft over x in [0.45, 0.6]: the mean draft over the data zone rises by about 6 %,
  // within the paper's 10 % criterion, so the averages alone would not show it
  const std::vector<EffectSetting> hidden = {{"patch", {{"x0", 0.45}, {"x1", 0.6}, {"factor", 1.25}}}};
  const Recording rec = record(hidden, 11);
  Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(e); };
  const Diagnosis d = diagnose(rec, sim, candidates());
  INFO(diagnosis_report_md(rec, d));
  REQUIRE(names(d) == std::vector<std::string>{"patch"});
  const auto& a = d.accepted[0];
  CHECK(std::abs(a.value - 1.25) <= 0.25 * 0.25);                  // magnitude of the effect within 25 %
  CHECK(std::abs(a.setting.params.at("x0") - 0.45) < 0.01);
  CHECK(std::abs(a.setting.params.at("x1") - 0.6) < 0.01);
  CHECK(d.fit_after.rms_fx < 0.5 * d.fit_before.rms_fx);
  // the criterion: the held-out systematic residual at most half the base's
  CHECK(d.fit_after.sys_fx_held.rms <= 0.5 * d.fit_before.sys_fx_held.rms);
  CHECK(d.accepted[0].heldout_fall.p_value < 0.01);
  CHECK(d.unexplained.force.regions.empty());
  CHECK(d.withdrawn.empty());
  REQUIRE(!d.located_base.force.regions.empty());
  const std::string js = diagnosis_json(rec, d);
  CHECK(js.find("\"accepted_effects\"") != std::string::npos);
  CHECK(js.find("\"mismatches\"") != std::string::npos);
}

TEST_CASE("diagnose: two hidden effects at once", "[diagnosis][diagnose]") {
  const std::vector<EffectSetting> hidden = {{"hard_pan", {{"factor", 2.0}}}, {"rolling", {{"factor", 1.6}}}};
  const Recording rec = record(hidden, 21);
  Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(e); };
  const Diagnosis d = diagnose(rec, sim, candidates());
  INFO(diagnosis_report_md(rec, d));
  REQUIRE(names(d) == std::vector<std::string>{"hard_pan", "rolling"});
  for (const auto& a : d.accepted) {
    const double truth = a.setting.name == "hard_pan" ? 2.0 : 1.6;
    CHECK(std::abs(a.value - 1.0 - (truth - 1.0)) <= 0.25 * (truth - 1.0));   // magnitude (factor - 1) within 25 %
  }
  CHECK(d.fit_after.rms_fx < 0.5 * d.fit_before.rms_fx);
  CHECK(d.fit_after.rms_profile < 0.5 * d.fit_before.rms_profile);
  CHECK(d.fit_after.sys_fx_held.rms <= 0.5 * d.fit_before.sys_fx_held.rms);
  CHECK(d.fit_after.sys_profile_held.rms <= 0.5 * d.fit_before.sys_profile_held.rms);
  CHECK(d.unexplained.force.regions.empty());
  CHECK(d.unexplained.profile.regions.empty());
}

TEST_CASE("diagnose: adhesion alone, and the report says it in words", "[diagnosis][diagnose]") {
  const std::vector<EffectSetting> hidden = {{"adhesion", {{"gamma", 3.0}}}};
  const Recording rec = record(hidden, 31);
  Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(e); };
  const Diagnosis d = diagnose(rec, sim, candidates());
  const std::string md = diagnosis_report_md(rec, d);
  INFO(md);
  REQUIRE(names(d) == std::vector<std::string>{"adhesion"});
  CHECK(std::abs(d.accepted[0].value - 3.0) <= 0.25 * 3.0);
  CHECK(d.fit_after.sys_fx_held.rms <= 0.5 * d.fit_before.sys_fx_held.rms);
  CHECK_THAT(md, Catch::Contains("Systematic residual"));
  CHECK_THAT(diagnosis_json(rec, d), Catch::Contains("\"heldout_systematic_draft_N\""));
  CHECK(md.find("soil-tool adhesion") != std::string::npos);
  CHECK(md.find("simulations in") != std::string::npos);
}

TEST_CASE("diagnose: a candidate the recording points to is tried with nothing located, and must still pass",
          "[diagnosis][diagnose]") {
  for (std::uint64_t seed : {4u, 5u}) {
    const Recording rec = record({}, seed);
    auto cands = candidates();
    cands[1].evidence = "test: the recording points to it";
    int sims = 0;
    Simulator sim = [&](const std::vector<EffectSetting>& e) { ++sims; return toy(e); };
    const Diagnosis d = diagnose(rec, sim, cands);
    INFO(diagnosis_report_md(rec, d));
    REQUIRE(d.located_base.force.regions.empty());
    CHECK(sims >= 2);   // the base run and at least the screening run of the pointed-to candidate
    CHECK(d.accepted.empty());
    bool said = false;
    for (const auto& l : d.log) said = said || l.find("trying what the recording itself points to") != std::string::npos;
    CHECK(said);
  }
}

namespace {
// A toy "bin": the toy model plus that bin's own AR(1) draft noise (fixed by the bin's seed, the
// same for every setting, as a DEM bin's realization is).
SimResult toy_on_bin(const std::vector<EffectSetting>& e, std::uint64_t bin, double sd = 30) {
  SimResult r = toy(e);
  std::mt19937_64 g(1000 + bin);
  std::normal_distribution<double> N(0, 1);
  double u = N(g);
  for (double& f : r.force.fx) {
    u = 0.5 * u + std::sqrt(1 - 0.25) * N(g);
    f += sd * u;
  }
  return r;
}
}  // namespace

TEST_CASE("diagnose: mean_result averages traces and profiles over runs", "[diagnosis][diagnose]") {
  const SimResult a = toy_on_bin({}, 1), b = toy_on_bin({}, 2);
  const SimResult m = mean_result({a, b});
  REQUIRE(m.force.x.size() == a.force.x.size());
  for (std::size_t i : {0u, 17u, 500u, 1000u}) CHECK(m.force.fx[i] == Approx(0.5 * (a.force.fx[i] + b.force.fx[i])));
  // a trace on other samples is interpolated onto the first's x
  SimResult c = a;
  for (double& x : c.force.x) x += 0.0005;
  const SimResult mc = mean_result({a, c});
  CHECK(mc.force.fx[100] == Approx(0.5 * (a.force.fx[100] + 0.5 * (a.force.fx[99] + a.force.fx[100]))));
  // profiles: the mean of the runs with a value; NaN only where none has one
  SimResult d = a;
  d.profiles[0].z[3] = NAN;
  const SimResult md = mean_result({a, d});
  CHECK(md.profiles[0].z[3] == Approx(a.profiles[0].z[3]));
  CHECK(md.layer_draft.at("deep") == Approx(300));
  SimResult e = a;
  e.profiles.pop_back();
  CHECK_THROWS_AS(mean_result({a, e}), std::invalid_argument);
  CHECK_THROWS_AS(mean_result({}), std::invalid_argument);
}

TEST_CASE("diagnose: ensemble mode takes the noise from the members' spread and the model as their mean",
          "[diagnosis][diagnose]") {
  constexpr int K = 4;
  std::vector<SimResult> members;
  for (int j = 0; j < K; ++j) members.push_back(toy_on_bin({}, static_cast<std::uint64_t>(j)));
  int sims = 0;
  Simulator sim = [&](const std::vector<EffectSetting>& e) {
    ++sims;
    std::vector<SimResult> runs;
    for (int j = 0; j < K; ++j) runs.push_back(toy_on_bin(e, static_cast<std::uint64_t>(j)));
    return mean_result(runs);
  };
  DiagnosisOptions opt;
  opt.ensemble = &members;
  // the recording: another bin's realization (sd 30) and no measurement noise
  auto recording = [&](const std::vector<EffectSetting>& hidden, std::uint64_t bin) {
    const SimResult t = toy_on_bin(hidden, bin);
    Recording rec = record({}, 5, 0.0, 2);
    rec.force.fx = std::vector<double>(t.force.fx.begin(), t.force.fx.end());
    rec.force.fx.resize(rec.force.x.size());
    return rec;
  };
  SECTION("no effect: the noise is one bin's scatter times sqrt(1 + 1/K), nothing accepted") {
    const Recording rec = recording({}, 77);
    const Diagnosis d = diagnose(rec, sim, candidates(), opt);
    INFO(diagnosis_report_md(rec, d));
    CHECK(d.ensemble == K);
    CHECK(d.sigma_force == Approx(30 * std::sqrt(1 + 1.0 / K)).epsilon(0.2));
    CHECK(d.rho_force > 0.2);
    CHECK(d.accepted.empty());
    CHECK(d.simulations == sims + 1);   // the base ensemble counts as one simulation
    CHECK_THAT(diagnosis_report_md(rec, d), Catch::Contains("each the mean of 4 runs"));
    const std::string js = diagnosis_json(rec, d);
    CHECK(js.find("\"dem_runs\"") != std::string::npos);
    CHECK(js.find("\"estimated_from\": \"ensemble\"") != std::string::npos);
  }
  SECTION("a hidden patch is named and fitted, and the residual against the mean halves") {
    const std::vector<EffectSetting> hidden = {{"patch", {{"x0", 0.45}, {"x1", 0.6}, {"factor", 1.25}}}};
    const Recording rec = recording(hidden, 78);
    const Diagnosis d = diagnose(rec, sim, candidates(), opt);
    INFO(diagnosis_report_md(rec, d));
    REQUIRE(names(d) == std::vector<std::string>{"patch"});
    CHECK(std::abs(d.accepted[0].value - 1.25) <= 0.25 * 0.25);
  }
}

namespace {
// One toy recording diagnosed: is exactly `truth` accepted, its magnitude within 25 % of its
// distance from neutral?
struct Outcome {
  bool right = false, any = false, unexplained = false;
};
Outcome diagnose_toy(const std::vector<EffectSetting>& hidden, std::uint64_t seed, const std::string& truth = "",
                     const std::string& magnitude = "", double value = 0, double none = 0) {
  const Recording rec = record(hidden, seed);
  Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(e); };
  const Diagnosis d = diagnose(rec, sim, candidates(true));
  if (std::getenv("DIAG_PRINT_TOY")) std::printf("%s\n", diagnosis_report_md(rec, d).c_str());
  Outcome o;
  o.any = !d.accepted.empty();
  o.unexplained = !d.unexplained.force.regions.empty() || !d.unexplained.profile.regions.empty();
  if (d.accepted.size() == 1 && d.accepted[0].setting.name == truth)
    o.right = std::abs(d.accepted[0].setting.params.at(magnitude) - value) <= 0.25 * std::abs(value - none);
  return o;
}

struct PowerRow {
  std::string effect, magnitude;
  double none;
  std::vector<double> values;
  std::map<std::string, double> fixed;
};

// The toy power curve: for each toy effect, the share of `seeds` recordings in which exactly it is
// found within 25 % at each magnitude, the smallest magnitude found 9 times in 10 (NaN: none on the
// grid), and the false discoveries on `nulls` recordings without an effect.
std::string toy_power_curve(int seeds, int nulls) {
  const std::vector<PowerRow> rows = {
      {"adhesion", "gamma", 0, {0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0}, {}},
      {"rolling", "factor", 1, {1.02, 1.05, 1.1, 1.2, 1.3, 1.5, 2.0}, {}},
      {"hard_pan", "factor", 1, {1.02, 1.05, 1.1, 1.2, 1.5, 2.0}, {}},
      {"patch", "factor", 1, {1.02, 1.05, 1.1, 1.15, 1.25, 1.5}, {{"x0", 0.45}, {"x1", 0.6}}},
  };
  std::ostringstream os;
  os << "| toy effect | magnitude: found (of " << seeds << ") | smallest found >= 9 in 10 |\n|---|---|---|\n";
  for (const PowerRow& r : rows) {
    os << "| " << r.effect << " (" << r.magnitude << ") | ";
    double smallest = NAN;
    for (double v : r.values) {
      int found = 0;
      for (int s = 0; s < seeds; ++s) {
        EffectSetting e{r.effect, r.fixed};
        e.params[r.magnitude] = v;
        found += diagnose_toy({e}, 5000 + 97 * static_cast<std::uint64_t>(s), r.effect, r.magnitude, v, r.none).right ? 1 : 0;
      }
      os << v << ": " << found << "; ";
      if (std::isnan(smallest) && 10 * found >= 9 * seeds) smallest = v;
    }
    os << "| " << smallest << " |\n";
  }
  int any = 0, unexplained = 0;
  for (int s = 0; s < nulls; ++s) {
    const Outcome o = diagnose_toy({}, 90000 + static_cast<std::uint64_t>(s));
    any += o.any ? 1 : 0;
    unexplained += o.unexplained ? 1 : 0;
  }
  os << "\nNo-effect recordings: " << any << " of " << nulls << " accepted an effect (false discoveries); " << unexplained
     << " of " << nulls << " reported a located but unexplained mismatch (false locations).\n";
  return os.str();
}
}  // namespace

// Reduced (CI): the two ends of the power curve. A magnitude of each effect that the full curve
// (tests/diagnosis/toy_power_curve.md) finds 10 times in 10 is found in all of 5 other
// recordings, and 40 no-effect recordings accept nothing.
TEST_CASE("diagnose: toy power, reduced: clear effects found, nulls accept nothing", "[diagnosis][diagnose][power]") {
  const std::vector<std::pair<EffectSetting, std::pair<std::string, double>>> clear = {
      {{"adhesion", {{"gamma", 3.0}}}, {"gamma", 0}},
      {{"rolling", {{"factor", 1.5}}}, {"factor", 1}},
      {{"hard_pan", {{"factor", 2.0}}}, {"factor", 1}},
      {{"patch", {{"x0", 0.45}, {"x1", 0.6}, {"factor", 1.25}}}, {"factor", 1}},
  };
  for (const auto& [e, m] : clear)
    for (std::uint64_t s = 0; s < 5; ++s) {
      INFO(e.name << " seed " << s);
      CHECK(diagnose_toy({e}, 7000 + s, e.name, m.first, e.params.at(m.first), m.second).right);
    }
  int any = 0;
  for (std::uint64_t s = 0; s < 40; ++s) any += diagnose_toy({}, 80000 + s).any ? 1 : 0;
  CHECK(any == 0);
}

// The full toy power curve and false-discovery rate (hidden: `test_diagnosis "[.power_curve]"`,
// about a minute; DIAG_POWER_OUT=FILE writes the table there, else it is printed). It is a
// property of the TOY model (tests/diagnosis/test_diagnose.cpp: 1000 N draft, 30 N AR(1) noise
// of rho 0.5, 0.6 m data zone of 600 samples, 4 stations), not of a DEM trench.
TEST_CASE("diagnose: toy power curve and false discoveries", "[.power_curve]") {
  const std::string t = toy_power_curve(10, 500);
  if (const char* f = std::getenv("DIAG_POWER_OUT")) {
    std::FILE* o = std::fopen(f, "w");
    REQUIRE(o);
    std::fputs(t.c_str(), o);
    std::fclose(o);
  } else {
    std::fputs(t.c_str(), stdout);
  }
  SUCCEED();
}

// The registered candidates (default_candidates: each effect's own spec from its file) driving the
// loop on the toy: the toy reads the registry's names and magnitudes (adhesion surface_energy as
// the toy's gamma, hard_pan strength_factor as its deep-layer factor, rolling_resistance factor,
// patch strength_factor over x0..x1); stratification, bond_spread and recorded_speed do nothing
// in the toy and must be rejected.
TEST_CASE("diagnose: the registry's candidates on the toy", "[diagnosis][diagnose]") {
  auto translate = [](const std::vector<EffectSetting>& in) {
    std::vector<EffectSetting> out;
    for (const EffectSetting& e : in) {
      if (e.name == "adhesion") out.push_back({"adhesion", {{"gamma", e.params.at("surface_energy")}}});
      if (e.name == "hard_pan") out.push_back({"hard_pan", {{"factor", e.params.at("strength_factor")}}});
      if (e.name == "rolling_resistance") out.push_back({"rolling", {{"factor", e.params.at("factor")}}});
      if (e.name == "patch")
        out.push_back({"patch", {{"x0", e.params.at("x0")}, {"x1", e.params.at("x1")}, {"factor", e.params.at("strength_factor")}}});
    }
    return out;
  };
  Simulator sim = [&](const std::vector<EffectSetting>& e) { return toy(translate(e)); };
  CandidateOptions copt;
  copt.layer_bottoms = {0.06, 0.12, 0.6};
  SECTION("adhesion hidden") {
    const Recording rec = record({{"adhesion", {{"gamma", 3.0}}}}, 51);
    const Diagnosis d = diagnose(rec, sim, default_candidates(rec, copt));
    INFO(diagnosis_report_md(rec, d));
    REQUIRE(names(d) == std::vector<std::string>{"adhesion"});
    CHECK(std::abs(d.accepted[0].value - 3.0) <= 0.25 * 3.0);
    std::set<std::string> rejected;
    for (const auto& r : d.rejected) rejected.insert(r.effect);
    CHECK(rejected.count("stratification") == 1);
    CHECK(rejected.count("recorded_speed") == 1);   // no speed column
  }
  SECTION("nothing hidden") {
    for (std::uint64_t seed : {52u, 53u}) {
      const Recording rec = record({}, seed);
      const Diagnosis d = diagnose(rec, sim, default_candidates(rec, copt));
      INFO(diagnosis_report_md(rec, d));
      CHECK(d.accepted.empty());
    }
  }
}
