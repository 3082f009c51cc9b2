// Scalar recordings (diagnosis/recording.hpp) and their diagnosis (diagnosis/scalars.hpp): the
// paper's field numbers load, bad ones are refused with the key named, and the screen rules
// candidates in or out by closed-form toy simulations, never accepting one.
#include "diagnosis/recording.hpp"
#include "diagnosis/scalars.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace diagnosis;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

const fs::path kRoot = TRENCH_SOURCE_DIR;

struct Folder {
  fs::path path;
  explicit Folder(const std::string& tag) {
    path = fs::temp_directory_path() / ("trench-scalars-" + std::to_string(::getpid()) + "-" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void put(const std::string& name, const std::string& text) const { std::ofstream(path / name) << text; }
};

const std::string kHead = "[recording]\nname = \"t\"\n[conditions]\ndepth_m = 0.18\nnominal_speed_mps = 1.39\n";

std::string load_error(const std::string& toml, const std::string& extra_file = "") {
  Folder f("bad");
  f.put("recording.toml", toml);
  if (!extra_file.empty()) f.put(extra_file, "x\n");
  try {
    load_scalar_recording(f.path);
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("scalar recording: the paper's field numbers load", "[diagnosis][scalars]") {
  const fs::path dir = kRoot / "cases" / "field_paper";
  REQUIRE(is_scalar_recording(dir));
  const ScalarRecording r = load_scalar_recording(dir);
  REQUIRE(r.quantities.size() == 3);
  CHECK(r.quantities[0].key == "draft_force_N");
  CHECK(r.quantities[0].value == Approx(1526.94));
  CHECK(r.quantities[1].value == Approx(249.6));
  CHECK(r.quantities[2].value == Approx(52.8));
  CHECK_FALSE(r.quantities[0].sd);
  CHECK(r.depth == Approx(0.18));
  CHECK(r.lab.size() == 6);
  // a full recording is not a scalar one, and the full loader refuses a scalar one by name
  CHECK_FALSE(is_scalar_recording(kRoot / "cases" / "concealed" / "rec_08"));
  CHECK_THROWS_WITH(load_recording(dir), Contains("a scalar recording"));
}

TEST_CASE("scalar recording: bad files are refused with the key named", "[diagnosis][scalars]") {
  CHECK_THAT(load_error(kHead), Contains("missing table [scalars]"));
  CHECK_THAT(load_error(kHead + "[scalars]\n"), Contains("at least one of"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_N = 1500\n"), Contains("unknown key 'draft_N'"));
  CHECK_THAT(load_error(kHead + "[scalars]\ntrench_width_mm = 0.2496\n"), Contains("in mm, not m"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = nan\n"), Contains("draft_force_N"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = -3\n"), Contains("draft force"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = 1500\n[scalars.sd]\nridge_height_mm = 3\n"),
             Contains("unknown key 'ridge_height_mm'"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = 1500\n[scalars.sd]\ndraft_force_N = 0\n"),
             Contains("standard deviation"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = 1500\n", "force.csv"), Contains("takes no force.csv"));
  CHECK_THAT(load_error("[recording]\nname = \"t\"\n[conditions]\ndepth_m = 180\nnominal_speed_mps = 1.39\n[scalars]\ndraft_force_N = 1\n"),
             Contains("depth_m"));
  CHECK_THAT(load_error(kHead + "[scalars]\ndraft_force_N = 1500\n[noise]\nforce_N = 3\n"), Contains("unknown key or table 'noise'"));
  // an sd that is given is read
  Folder f("sd");
  f.put("recording.toml", kHead + "[scalars]\ndraft_force_N = 1500\n[scalars.sd]\ndraft_force_N = 120\n");
  const ScalarRecording r = load_scalar_recording(f.path);
  REQUIRE(r.quantities.size() == 1);
  REQUIRE(r.quantities[0].sd);
  CHECK(*r.quantities[0].sd == Approx(120));
}

namespace {

// A toy model: draft = 2000 N times the candidate's response, width produced only when a
// magnitude opens the trench; every call counted.
struct Toy {
  int calls = 0;
  ScalarSim operator()(const std::vector<EffectSetting>& s) {
    ++calls;
    double draft = 2000, width = NAN;
    for (const auto& e : s) {
      const double f = e.params.at("f");
      if (e.name == "soft") draft = 2000 * f;                       // probe 0.5: 1000 N
      if (e.name == "hard") draft = 2000 * (1 + 0.5 * (f - 1));      // probe 3: 4000 N
      if (e.name == "invisible") draft = 2000 - 5 * (f - 1);         // 5 N per unit
      if (e.name == "far") draft = 2000 - 200 * (f - 1);             // needs f = 3.5
    }
    ScalarSim r;
    r.q["draft_force_N"] = {draft, 20.0, 300};
    r.q["trench_width_mm"] = {width, NAN, 0};
    return r;
  }
};

CandidateSpec cand(const std::string& name, double probe, double lo, double hi) {
  return CandidateSpec{name, "toy effect", "f", "", 1, probe, lo, hi, {}, {}, {}};
}

}  // namespace

TEST_CASE("scalar diagnosis: candidates ruled in and out, none accepted", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.depth = 0.18;
  rec.nominal_speed = 1.39;
  rec.quantities = {{"draft_force_N", 1500.0, std::nullopt}, {"trench_width_mm", 250.0, std::nullopt}};
  Toy toy;
  ScalarSim replicate;
  replicate.q["draft_force_N"] = {2040, 20.0, 300};
  replicate.q["trench_width_mm"] = {NAN, NAN, 0};
  std::vector<CandidateSpec> cs = {cand("soft", 0.5, 0.1, 5), cand("hard", 3, 1, 5), cand("invisible", 3, 0.1, 5),
                                   cand("far", 1.5, 0.5, 2), cand("placed", 2, 0.1, 5)};
  cs.back().place = [](const Located&, std::map<std::string, double>&, double&) { return std::string("no draft region was located"); };
  const ScalarDiagnosis d = diagnose_scalars(rec, [&](const std::vector<EffectSetting>& s) { return toy(s); }, replicate, cs);

  // the noise: the replicate's difference (40 / sqrt 2) beats the within-run 20 N
  REQUIRE(d.mismatches.size() == 2);
  const ScalarMismatch& m = d.mismatches[0];
  CHECK(m.noise == Approx(40 / std::sqrt(2.0)));
  CHECK(m.noise_within == Approx(20));
  CHECK(m.relative == Approx(500.0 / 1500.0));   // the model is 33 % high
  CHECK(m.z == Approx(-500 / (40 / std::sqrt(2.0))));
  CHECK(m.significant);
  CHECK_FALSE(d.mismatches[1].measured);         // no trench in the model: a mismatch of kind
  CHECK(d.mismatches[1].significant);
  CHECK(d.primary == "draft_force_N");

  auto find = [&](const std::string& n) -> const ScalarCandidate& {
    for (const auto& c : d.candidates)
      if (c.effect == n) return c;
    FAIL("no candidate " << n);
    return d.candidates.front();
  };
  const ScalarCandidate& soft = find("soft");
  REQUIRE(soft.consistent);
  CHECK(soft.needed == Approx(0.75));            // 2000 x 0.75 = 1500 N
  CHECK(soft.predicted.at("draft_force_N") == Approx(1500));
  REQUIRE(soft.checked);
  CHECK(soft.at_needed.at("draft_force_N") == Approx(1500));
  CHECK(soft.checked_misfit == Approx(0).margin(1e-9));
  CHECK_FALSE(soft.extrapolated);
  // one-sided (bounds [1, 5]): matching would need 0.5, on the other side of "none"
  CHECK_THAT(find("hard").why, Contains("moves the draft force away"));
  CHECK_THAT(find("hard").why, Contains("= 0.5, lies outside its bounds [1, 5]"));
  CHECK_THAT(find("invisible").why, Contains("within the noise"));
  CHECK_THAT(find("far").why, Contains("outside its bounds"));
  CHECK_THAT(find("placed").why, Contains("no draft region was located"));
  CHECK_FALSE(find("placed").screened);
  // base + 4 probes (not the refused placement) + 1 check
  CHECK(d.simulations == 6);
  CHECK(toy.calls == 6);

  const nlohmann::json j = nlohmann::json::parse(scalar_diagnosis_json(rec, d));
  CHECK(j["accepted_effects"].empty());
  CHECK(j["consistent_effects"].size() == 1);
  CHECK(j["rejected_effects"].size() == 4);
  CHECK(j["mismatches"][1]["simulated"].is_null());
  const std::string md = scalar_diagnosis_report_md(rec, d);
  CHECK_THAT(md, Contains("Nothing is accepted"));
  CHECK_THAT(md, Contains("33.3 % high"));
  CHECK_THAT(md, Contains("not produced by the model"));
  CHECK_THAT(md, Contains("None of the 4 candidates' probe runs produces a trench width"));
}

TEST_CASE("scalar diagnosis: a draft within the noise and a trench only some probes open", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 1990.0, std::nullopt}, {"trench_width_mm", 250.0, std::nullopt}};
  // the base opens no trench; the "soft" probe (f = 0.5) opens a 200 mm one
  auto sim = [](const std::vector<EffectSetting>& s) {
    ScalarSim r;
    double draft = 2000, width = NAN;
    for (const auto& e : s)
      if (e.name == "soft") {
        draft = 2000 * e.params.at("f");
        width = 200;
      }
    r.q["draft_force_N"] = {draft, 20.0, 300};
    r.q["trench_width_mm"] = {width, NAN, 0};
    return r;
  };
  ScalarSim replicate;
  replicate.q["draft_force_N"] = {2010, 20.0, 300};
  replicate.q["trench_width_mm"] = {NAN, NAN, 0};
  const ScalarDiagnosis d = diagnose_scalars(rec, sim, replicate, {cand("soft", 0.5, 0.1, 5)});
  CHECK_FALSE(d.mismatches[0].significant);   // 10 N against 20 N of noise
  CHECK(d.mismatches[1].significant);         // of kind
  std::string all;
  for (const auto& c : d.conclusions) all += c + "\n";
  CHECK_THAT(all, Contains("Probe runs that produce a trench width: soft (200.0 mm)"));
  CHECK_THAT(all, Contains("within the model's own noise"));
}

TEST_CASE("scalar diagnosis: numbers within the noise screen nothing", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 2010.0, 50.0}};
  Toy toy;
  ScalarSim replicate;
  replicate.q["draft_force_N"] = {2000, 20.0, 300};
  const ScalarDiagnosis d =
      diagnose_scalars(rec, [&](const std::vector<EffectSetting>& s) { return toy(s); }, replicate, {cand("soft", 0.5, 0.1, 5)});
  REQUIRE(d.mismatches.size() == 1);
  CHECK(d.mismatches[0].noise == Approx(std::sqrt(20.0 * 20.0 + 50.0 * 50.0)));   // the recording's sd in quadrature
  CHECK_FALSE(d.mismatches[0].significant);
  CHECK(d.simulations == 1);
  REQUIRE(d.candidates.size() == 1);
  CHECK_FALSE(d.candidates[0].screened);
  CHECK_THAT(d.candidates[0].why, Contains("nothing differs beyond the noise"));
  CHECK(d.recording_sd_given);
}

TEST_CASE("scalar diagnosis: a quantity without a noise estimate is not tested", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"trench_width_mm", 80.0, std::nullopt}};
  // the model opens the trench at one station only (no sd) and the replicate at none
  auto sim = [](const std::vector<EffectSetting>&) {
    ScalarSim r;
    r.q["trench_width_mm"] = {18.1, NAN, 1};
    return r;
  };
  ScalarSim replicate;
  replicate.q["trench_width_mm"] = {NAN, NAN, 0};
  const ScalarDiagnosis d = diagnose_scalars(rec, sim, replicate, {cand("soft", 0.5, 0.1, 5)});
  REQUIRE(d.mismatches.size() == 1);
  CHECK(d.mismatches[0].measured);
  CHECK(std::isnan(d.mismatches[0].z));
  CHECK_FALSE(d.mismatches[0].significant);
  CHECK(d.primary.empty());
  CHECK_THAT(d.conclusions[0], Contains("cannot be estimated"));
  CHECK(d.simulations == 1);
}

TEST_CASE("scalar diagnosis: a magnitude on the other side of none is extrapolated and checked", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 1500.0, std::nullopt}};
  Toy toy;
  ScalarSim replicate;
  replicate.q["draft_force_N"] = {2040, 20.0, 300};
  // the stronger-soil model probed at 3 (4000 N): 1500 N needs f = 0.5, within [0.1, 5]
  const ScalarDiagnosis d =
      diagnose_scalars(rec, [&](const std::vector<EffectSetting>& s) { return toy(s); }, replicate, {cand("hard", 3, 0.1, 5)});
  REQUIRE(d.candidates.size() == 1);
  const ScalarCandidate& c = d.candidates[0];
  REQUIRE(c.consistent);
  CHECK(c.extrapolated);
  CHECK(c.needed == Approx(0.5));
  REQUIRE(c.checked);
  CHECK(c.at_needed.at("draft_force_N") == Approx(1500));
  CHECK(d.simulations == 3);
}

// K >= 3 realizations: the model's value is their mean, its noise the mean's standard error, the
// threshold Student's t; probes on the base run's bin are paired changes added to that mean.
TEST_CASE("scalar diagnosis: several realizations give the mean, its standard error and a t threshold", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 1500.0, std::nullopt}};
  Toy toy;   // the base run: 2000 N
  std::vector<ScalarSim> reps(3);
  const double r[3] = {2100, 2200, 2300};
  for (int k = 0; k < 3; ++k) reps[k].q["draft_force_N"] = {r[k], 20.0, 300};
  const ScalarDiagnosis d = diagnose_scalars(rec, [&](const std::vector<EffectSetting>& s) { return toy(s); }, reps,
                                             {cand("soft", 0.5, 0.1, 5), cand("invisible", 3, 0.1, 5)});
  REQUIRE(d.mismatches.size() == 1);
  const ScalarMismatch& m = d.mismatches[0];
  CHECK(d.realizations == 4);
  CHECK(m.base_run == Approx(2000));
  CHECK(m.simulated == Approx(2150));                       // the mean of 2000, 2100, 2200, 2300
  const double s = std::sqrt((150.0 * 150 + 50 * 50 + 50 * 50 + 150 * 150) / 3);   // 129.1 N
  CHECK(m.sd_between == Approx(s));
  CHECK(m.noise == Approx(s / 2));                           // s / sqrt 4; the within-run 20 N is part of s
  CHECK(m.noise_one_run == Approx(s));
  CHECK(m.dof == Approx(3));
  CHECK(m.z_critical == Approx(3.182).epsilon(1e-3));       // t(0.975, 3), one quantity
  CHECK(m.z == Approx(-650 / (s / 2)));
  CHECK(m.significant);
  REQUIRE(d.candidates.size() == 2);
  // soft: the probe's paired change is -1000 N on the base bin, so 0.65 of it (f = 0.675) matches
  const ScalarCandidate& soft = d.candidates[0].effect == "soft" ? d.candidates[0] : d.candidates[1];
  const ScalarCandidate& inv = d.candidates[0].effect == "soft" ? d.candidates[1] : d.candidates[0];
  REQUIRE(soft.consistent);
  CHECK(soft.needed == Approx(0.675));
  CHECK(soft.predicted.at("draft_force_N") == Approx(1500));
  REQUIRE(soft.checked);
  CHECK(soft.at_needed.at("draft_force_N") == Approx(1350));   // the run itself, on the base bin
  CHECK(soft.checked_misfit == Approx(0).margin(1e-9));         // 2150 + (1350 - 2000)
  // invisible: -10 N at its probe, within a two-run difference's scatter (sqrt 2 x 129 N)
  CHECK_THAT(inv.why, Contains("within the noise of a difference of two runs (182.6)"));
  std::string all;
  for (const auto& c : d.conclusions) all += c + "\n";
  CHECK_THAT(all, Contains("the mean of 4 realizations"));
  CHECK_THAT(all, Contains("Student's t, 3.0 degrees of freedom"));
  const nlohmann::json j = nlohmann::json::parse(scalar_diagnosis_json(rec, d));
  CHECK(j["realizations"] == 4);
  CHECK(j["mismatches"][0]["realizations"].size() == 4);
  CHECK(j["mismatches"][0]["dof"].get<double>() == Approx(3));
  const std::string md = scalar_diagnosis_report_md(rec, d);
  CHECK_THAT(md, Contains("mean of 4 realizations"));
  CHECK_THAT(md, Contains("2000, 2100, 2200, 2300 N"));
  CHECK_THAT(md, Contains("3 replicates included"));
}

TEST_CASE("scalar diagnosis: with a recording sd the degrees of freedom follow Welch-Satterthwaite; a quantity some realizations lack is not produced",
          "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 1500.0, 50.0}, {"trench_width_mm", 250.0, std::nullopt}};
  auto sim = [](const std::vector<EffectSetting>&) {
    ScalarSim r;
    r.q["draft_force_N"] = {2000, 20.0, 300};
    r.q["trench_width_mm"] = {200, 5, 5};
    return r;
  };
  std::vector<ScalarSim> reps(3);
  const double r[3] = {2100, 2200, 2300};
  const double w[3] = {NAN, 210, NAN};
  for (int k = 0; k < 3; ++k) {
    reps[k].q["draft_force_N"] = {r[k], 20.0, 300};
    reps[k].q["trench_width_mm"] = {w[k], NAN, 0};
  }
  const ScalarDiagnosis d = diagnose_scalars(rec, sim, reps, {});
  REQUIRE(d.mismatches.size() == 2);
  const ScalarMismatch& m = d.mismatches[0];
  const double a = 129.0994 * 129.0994 / 4, b = 50.0 * 50.0;
  CHECK(m.noise == Approx(std::sqrt(a + b)).epsilon(1e-5));
  CHECK(m.dof == Approx(3 * (a + b) * (a + b) / (a * a)).epsilon(1e-5));   // 7.68
  CHECK(m.z_critical < 3.182);                                               // more dof than 3
  CHECK(m.z_critical > 2.241);                                               // fewer than the normal's (Bonferroni over 2)
  const ScalarMismatch& wm = d.mismatches[1];
  CHECK(wm.produced_in == 2);
  CHECK_FALSE(wm.measured);                  // 2 of 4 realizations open a trench: not a prediction
  CHECK(wm.significant);                     // a mismatch of kind
  std::string all;
  for (const auto& c : d.conclusions) all += c + "\n";
  CHECK_THAT(all, Contains("only 2 of 4 produce it"));
}

TEST_CASE("scalar diagnosis: no replicate is refused", "[diagnosis][scalars]") {
  ScalarRecording rec;
  rec.name = "toy";
  rec.quantities = {{"draft_force_N", 1500.0, std::nullopt}};
  Toy toy;
  CHECK_THROWS_AS(diagnose_scalars(rec, [&](const std::vector<EffectSetting>& s) { return toy(s); }, std::vector<ScalarSim>{}, {}),
                  std::invalid_argument);
}
