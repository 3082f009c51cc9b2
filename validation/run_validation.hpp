#pragma once
// `validate` end to end (issue #6; validation/validate.hpp has the plan, the case texts, the
// comparison and the report): the plan's DEM runs (three layers x angle of repose and direct
// shear, the field trench's bins and its variants) as child processes through the shared run cache
// (runs/run_cache.hpp), each under OUT/runs/<name>-<hash> so an interrupted validation resumes, then
// OUT/validation.json, OUT/REPORT.md and OUT/figures/.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/validate.hpp"

namespace trench::validation {

/// One DEM run of a validation.
struct ValidationRun {
  std::string label, name, text;        // what the log says, the cache folder's prefix, the case text
  std::vector<std::string> args_head;   // {"lab", "aor"} or {"run"}
  bool pictures = false;                // the field trench's bin 1 only
  double cost = 1;                      // relative to a lab test
  bool may_fail = false;                // a lab replicate: if it does not finish it is left out of its mean and named
};

/// The plan's runs, in order: the field trench's bins (bin 1, with pictures, first), the variants,
/// then per layer the angle-of-repose and shear-verification replicates and the Mohr-Coulomb shear
/// tests; aor[L], verify[L] and shear[L] index into runs.
struct ValidationRunList {
  std::vector<ValidationRun> runs;
  int bins = 1;
  std::vector<LayerSlice> layers;
  std::vector<std::vector<std::size_t>> aor, verify, shear;
};
ValidationRunList validation_runs(const ValidationPlan& plan);

/// The cost of a trench run relative to a lab test: particles x steps ~ width length / d^4.
double trench_cost(const std::string& text);

/// The cache folder of a run: out/runs/<name>-<first 12 hex digits of the hash of its case text,
/// its pictures and the version>.
std::filesystem::path validation_run_dir(const std::filesystem::path& out, const ValidationRun& r);

/// What one run gave: its summary (null when it did not finish) or why it did not finish.
struct ValidationRunResult {
  std::filesystem::path dir;
  nlohmann::json summary;
  std::string error;
  bool cached = false;
};

/// Runs the list through the cache with `exe`, `workers` at once. Throws std::runtime_error naming
/// the runs that failed (a trench run that did not finish, or any run that was interrupted: those
/// are recomputed by the next validate; the finished ones stay cached).
std::vector<ValidationRunResult> run_validation_runs(const ValidationRunList& list, const std::filesystem::path& out, int workers,
                                                     const std::filesystem::path& exe, const std::string& plan_path,
                                                     double& wall_seconds);

/// validation.json from the runs' results: assemble_validation, plus the summed DEM time, the
/// cached count and the run list. Throws when no run of a lab mean finished.
nlohmann::ordered_json validation_from_runs(const ValidationPlan& plan, const ValidationRunList& list,
                                           const std::vector<ValidationRunResult>& results, const std::filesystem::path& out,
                                           bool quick, double wall_seconds);

/// Copies the field trench's figures into out/figures/ and writes out/validation.json and
/// out/REPORT.md (atomically).
void write_validation(const nlohmann::ordered_json& v, const std::vector<ValidationRunResult>& results,
                      const std::filesystem::path& out);

/// The whole command: the plan (with `bins` > 0 replacing its trench_replicates), the runs, the
/// outputs; returns validation.json's content.
nlohmann::ordered_json run_validation(const std::string& plan_path, const std::filesystem::path& out, int workers, bool quick,
                                      int bins, const std::filesystem::path& exe);

}  // namespace trench::validation
