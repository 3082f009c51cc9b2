// Inputs found by the libFuzzer harnesses (tests/fuzz/, issue #23) for the case readers, kept in
// tests/fuzz/regressions/<reader>/: each must be refused with a CaseError that names the file
// (before the fix each crashed, hung or hit undefined behaviour). The files are copied next to
// the shipped cases first, where the harnesses wrote them, so that relative references resolve
// as they did while fuzzing.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <unistd.h>

#include "case_io/scene_case.hpp"
#include "case_io/toml_guard.hpp"
#include "case_io/soil_bin_case.hpp"

namespace fs = std::filesystem;

namespace {
// reader folder -> (the folder under cases/ the harness wrote its input in, the reader)
const std::map<std::string, std::pair<std::string, std::function<void(const std::string&)>>> kReaders = {
    {"scene", {"", [](const std::string& p) { trench::cases::SceneCase c; trench::cases::load_scene(p, c); }}},
    {"soil_bin", {"", [](const std::string& p) { trench::cases::SoilBinCase c; trench::cases::load_soil_bin_case(p, c); }}},
};
}  // namespace

TEST_CASE("case readers: the fuzzers' inputs are refused with a clear error", "[apps][case][fuzz]") {
  const fs::path src(TRENCH_SOURCE_DIR);
  const fs::path work = fs::temp_directory_path() / ("trench_fuzz_regressions_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  fs::copy(src / "cases", work / "cases", fs::copy_options::recursive);
  fs::copy(src / "meshes", work / "meshes", fs::copy_options::recursive);
  int n = 0;
  for (const auto& [reader, how] : kReaders) {
    const fs::path dir = src / "tests/fuzz/regressions" / reader;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      const fs::path input = work / "cases" / how.first / ("fuzz_regression_" + e.path().filename().string());
      fs::copy_file(e.path(), input, fs::copy_options::overwrite_existing);
      INFO(reader << ": " << e.path().filename().string());
      std::string message;
      try {
        how.second(input.string());
      } catch (const trench::cases::CaseError& err) {
        message = err.what();
      }
      INFO(message);
      CHECK(message.rfind(input.string() + ":", 0) == 0);
      CHECK(message.find('\n') == std::string::npos);
      ++n;
    }
  }
  CHECK(n > 0);
  fs::remove_all(work);
}

TEST_CASE("toml guard: non-ASCII text outside strings and comments is refused before toml++ sees it", "[apps][case][fuzz]") {
  // toml++ 3.3.0 reaches TOML_UNREACHABLE for these (case_io/toml_guard.hpp)
  CHECK(trench_toml::guard("a = 1\xC2\xA7\n").rfind("1:6: TOML syntax error: character U+00A7 outside a string or comment", 0) == 0);
  CHECK(trench_toml::guard("a = 1\nb \xE3\x84\x80= 2\n").rfind("2:3: TOML syntax error: character U+3100", 0) == 0);
  CHECK(trench_toml::guard("s = \"\"\"\\\n\xC2\xA7\"\"\"\n").find("2:1: TOML text: character U+00A7 right after a line-ending backslash") == 0);
  // valid files with non-ASCII text in comments and strings pass, as does a byte-order mark
  CHECK(trench_toml::guard("# 20 \xC2\xB0""C \xC3\x97 2, \xCE\xBC = 0.5\na = \"\xC3\xA9\xC2\xA7\" # \xC2\xA7\nb = '\xC2\xA7'\n"
                           "c = \"\"\"\n\xC2\xA7 \"\" \xC3\xA9\n\"\"\"\"\"\nd = '''\xC2\xA7'''\ne = \"\\\"\xC2\xA7\"\n").empty());
  CHECK(trench_toml::guard("\xEF\xBB\xBF""a = 1\n").empty());
  // found by the fuzzers on 2026-12-20: a quote glued to a bare value hid what followed from the
  // guard, and a backslash before a non-ASCII character reaches the same toml++ UB in a string
  CHECK(trench_toml::guard("e = 9'd\xEF\xBB\x9F'\n").rfind("1:6: TOML syntax error: a quote inside a bare value", 0) == 0);
  CHECK(trench_toml::guard("\"\"\"\"\"NS\\\\\"NS\\\xC6\xA9").find("a backslash before character U+01A9") != std::string::npos);
  CHECK(trench_toml::guard("a = \"x\\\xC2\xA7\"\n").find("1:7: TOML syntax error: a backslash before character U+00A7") == 0);
  CHECK(trench_toml::guard("a.'b'.\"c\" = [\"x\",'y', {k=\"v\"}]\n").empty());   // quotes where strings start
  // found on 2026-12-22 (fuzz_lab_case, after 817,216 executions): '{' and a quote inside a bare value
  // are part of the value for toml++, which then tests the non-ASCII character after them
  CHECK(trench_toml::guard("t= 0333-888888{\"888\xC8\xBF""8\n").rfind("1:16: TOML syntax error: a quote inside a bare value", 0) == 0);
  CHECK(trench_toml::guard("x = 1.\"\xC8\xBF\"\n").rfind("1:7: TOML syntax error: a quote inside a bare value", 0) == 0);
  CHECK(trench_toml::guard("s = \"\"\"a\\ \xEF\xB3\xBF\n\"\"\"\n").rfind("1:9: TOML syntax error: a backslash and white space before character U+FCFF", 0) == 0);
  CHECK(trench_toml::guard("NSlet = 1pU10surfac1.a=\"\\\\ppp\xEF\xB7\xBF 2\n").rfind("1:24: TOML syntax error: a quote inside a bare value", 0) == 0);
  CHECK(trench_toml::guard("[a.\"\xC3\xA9\"]\nb.\"\xC3\xA9\" = {c.'\xC3\xA9' = 1, d = [1, \"\xC3\xA9\"]}\ne = [\n  \"\xC3\xA9\",\n]\n").empty());
  // through a reader: the message names the file, line and column
  const fs::path p = fs::temp_directory_path() / ("trench_guard_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << "[soil_bin]\nlength = 1.2\xC2\xA1\n";
  trench::cases::SoilBinCase c;
  CHECK_THROWS_WITH(trench::cases::load_soil_bin_case(p.string(), c),
                    Catch::StartsWith(p.string() + ":2:13: TOML syntax error: character U+00A1 outside a string or comment"));
  fs::remove(p);
}
