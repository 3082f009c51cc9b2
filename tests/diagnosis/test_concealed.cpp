// The proof on concealed data of issue #7: `trench-simulation diagnose` (apps/cmd_diagnose.cpp)
// on the recordings of cases/concealed/ (made by cases/concealed/make.sh from
// cases/diagnosis_small.toml, each from a bin of another seed, with 3 N and 1 mm of noise), their
// truth read from tests/diagnosis/concealed/truth_NN.json, which the diagnosis never sees.
// Checked for each recording, as the issue asks:
//   - the accepted effects are exactly the hidden ones (none for the no-effect recordings);
//   - each fitted magnitude is within 25 % of the truth;
//   - the held-out systematic residual (diagnosis/systematic.hpp) falls by at least half, for the
//     draft and for the profile where the base's exceeds the noise of a block mean (issue #21;
//     the raw RMS is printed, not checked).
// Every check is reported (DIAG_PRINT=1 prints the numbers). The full set is labelled
// `validation` (target test_diagnosis_concealed_validation, about 1 to 6 minutes a recording on
// one core); the CI-scale target runs one no-effect recording. TRENCH_CONCEALED_ENSEMBLE=K runs
// every diagnosis in ensemble mode (diagnose --ensemble K: K times the cost).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cmd_diagnose.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

// trench::apps::exit_code() comes from tests/support/exit_code_stub.cpp

namespace {

const fs::path kRoot = TRENCH_SOURCE_DIR;

json read_json(const fs::path& p) {
  std::ifstream f(p);
  REQUIRE(f.good());
  json j;
  f >> j;
  return j;
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("trench_concealed_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(std::rand()));
    fs::create_directories(path);
  }
  ~TempDir() {
    if (!std::getenv("DIAG_KEEP")) {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  }
};

// The magnitude parameter the diagnosis fits for each effect (diagnosis/candidates.cpp).
const std::map<std::string, std::string> kMagnitude = {
    {"adhesion", "surface_energy"},       {"hard_pan", "strength_factor"}, {"patch", "strength_factor"},
    {"stratification", "contrast"},       {"rolling_resistance", "factor"}, {"recorded_speed", "speed_factor"},
    {"bond_spread", "spread"}};

void print(const std::string& s) {
  if (std::getenv("DIAG_PRINT")) std::printf("  concealed: %s\n", s.c_str());
}

void check_concealed(const std::string& nn, const std::vector<std::string>& only = {}) {
  const fs::path rec = kRoot / "cases" / "concealed" / ("rec_" + nn);
  const json truth = read_json(kRoot / "tests" / "diagnosis" / "concealed" / ("truth_" + nn + ".json"));
  TempDir d;
  trench::apps::DiagnoseOptions o;
  o.case_path = (kRoot / "cases" / "diagnosis_small.toml").string();
  o.recording_dir = rec.string();
  o.out_dir = (d.path / "out").string();
  o.effects = only;
  o.threads = 1;
  // TRENCH_CONCEALED_ENSEMBLE=K: every model the mean of K bins (diagnose --ensemble K)
  if (const char* e = std::getenv("TRENCH_CONCEALED_ENSEMBLE")) o.ensemble = std::max(1, std::atoi(e));
  REQUIRE(trench::apps::run_diagnose(o) == 0);
  const json dj = read_json(d.path / "out" / "diagnosis.json");
  REQUIRE(fs::exists(d.path / "out" / "REPORT.md"));

  std::set<std::string> hidden, named;
  std::map<std::string, double> truth_value;
  for (const json& e : truth.at("effects")) {
    const std::string n = e.at("name");
    hidden.insert(n);
    truth_value[n] = e.at("params").at(kMagnitude.at(n)).get<double>();
  }
  for (const json& a : dj.at("accepted_effects")) named.insert(a.at("effect").get<std::string>());
  std::string hs, ns;
  for (const auto& s : hidden) hs += s + " ";
  for (const auto& s : named) ns += s + " ";
  const double f0 = dj.at("fit_before").at("rms_draft_N"), f1 = dj.at("fit_after").at("rms_draft_N");
  const double p0 = dj.at("fit_before").at("rms_profile_mm"), p1 = dj.at("fit_after").at("rms_profile_mm");
  print("rec_" + nn + ": hidden [" + hs + "] named [" + ns + "] draft RMS " + std::to_string(f0) + " -> " +
        std::to_string(f1) + " N, profile RMS " + std::to_string(p0) + " -> " + std::to_string(p1) + " mm, " +
        std::to_string(dj.at("simulations").get<int>()) + " simulations");
  INFO("recording rec_" << nn << ": hidden [" << hs << "], named [" << ns << "]");
  CHECK(named == hidden);
  for (const json& a : dj.at("accepted_effects")) {
    const std::string n = a.at("effect");
    if (!truth_value.count(n)) continue;
    const double v = a.at("value").get<double>();
    print("rec_" + nn + ": " + n + " fitted " + std::to_string(v) + ", truth " + std::to_string(truth_value[n]));
    INFO(n << ": fitted " << v << ", truth " << truth_value[n]);
    CHECK(std::abs(v - truth_value[n]) <= 0.25 * std::abs(truth_value[n]));
  }
  // the criterion (issue #21): the held-out systematic residual at most half the base's, for the
  // draft and for the profile wherever the base's exceeds the noise of a block mean (a hard pan
  // leaves the profile alone: nothing systematic there to halve); the raw RMS is printed above,
  // never checked (it cannot fall below one realization's scatter)
  if (!hidden.empty())
    for (const char* k : {"heldout_systematic_draft_N", "heldout_systematic_profile_mm"}) {
      const json& b = dj.at("fit_before").at(k);
      const json& a = dj.at("fit_after").at(k);
      const double s0 = b.at("systematic"), s1 = a.at("systematic"), noise = b.at("noise_block_rms");
      print("rec_" + nn + ": " + k + " " + std::to_string(s0) + " -> " + std::to_string(s1) + " (block noise " +
            std::to_string(noise) + ")");
      INFO(k << ": " << s0 << " -> " << s1 << " (noise of a block mean " << noise << ")");
      if (s0 > noise) CHECK(s1 <= 0.5 * s0);
    }
}

}  // namespace

#ifndef TRENCH_VALIDATION
// --replicates: fewer than two realizations, or more than one replicate for a recording with a
// trace, is refused before anything runs; so is --ensemble out of range or for a scalar recording.
TEST_CASE("diagnose_replicates_option_is_checked", "[diagnosis][concealed]") {
  TempDir d;
  trench::apps::DiagnoseOptions o;
  o.case_path = (kRoot / "cases" / "diagnosis_small.toml").string();
  o.recording_dir = (kRoot / "cases" / "concealed" / "rec_08").string();
  o.out_dir = (d.path / "out").string();
  o.replicates = 1;
  CHECK_THROWS_WITH(trench::apps::run_diagnose(o), Catch::Contains("--replicates must be at least 2"));
  o.replicates = 3;
  CHECK_THROWS_WITH(trench::apps::run_diagnose(o), Catch::Contains("only a scalar recording takes more than one replicate"));
  o.replicates = 2;
  o.ensemble = 0;
  CHECK_THROWS_WITH(trench::apps::run_diagnose(o), Catch::Contains("--ensemble must lie in [1, 16]"));
  o.ensemble = 2;   // a scalar recording takes --replicates, not --ensemble
  o.recording_dir = (kRoot / "cases" / "field_paper").string();
  CHECK_THROWS_WITH(trench::apps::run_diagnose(o), Catch::Contains("--ensemble is for recordings with a trace"));
  CHECK_FALSE(fs::exists(d.path / "out"));
}

// CI scale: a recording with no hidden effect gives no accepted effect (two bins and two runs
// when nothing is located, about 1.5 minutes on one core).
TEST_CASE("concealed_ci_no_effect_accepts_nothing", "[diagnosis][concealed]") { check_concealed("08"); }
#else
#define CONCEALED(NN) \
  TEST_CASE("concealed_validation_rec_" NN, "[diagnosis][concealed][validation]") { check_concealed(NN); }
CONCEALED("01")
CONCEALED("02")
CONCEALED("03")
CONCEALED("04")
CONCEALED("05")
CONCEALED("06")
CONCEALED("07")
CONCEALED("08")
CONCEALED("09")
CONCEALED("10")
#endif
