#pragma once
// The DEM lab runs of `calibrate` through the shared run cache (runs/run_cache.hpp): each run lives
// in OUT/runs/<hash of its case text>/ (case.toml, log.txt, out/summary.json). A run with a summary
// is done; a verification replicate that did not finish (may_fail) is marked (runs::kNotFinished)
// and not re-run either. Everything else is run (again).
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/pipeline/calibrate.hpp"
#include "runs/run_cache.hpp"   // kNotFinished

namespace trench::calibration_pipeline {

using runs::kNotFinished;

// The response in a lab summary: `angle_deg`, or `shear_strength_kPa` at one normal stress
// (plan.response_at). Throws std::runtime_error naming the file and the key when it is missing.
double read_response(const std::filesystem::path& summary, const CalibrationPlan& plan);

// Every response of a finished run into `r`: {read_response} for a one-response plan; for an
// envelope plan the strength at each plan.envelope_kPa (r.response NaN). Throws as read_response.
void read_responses(const std::filesystem::path& summary, const CalibrationPlan& plan, PointResult& r);

// "angle_deg = 31.2" or "shear_strength_kPa = 20.1 / 33.8 / 61 / 117 at 25 / 50 / 100 / 200 kPa":
// the responses of a result, for the progress lines.
std::string response_text(const PointResult& r, const CalibrationPlan& plan);

// Fills the run folder of every job (relative to out_dir) and the outcome of those already in
// the cache (a response, or failed with the recorded error for a may_fail job); returns the
// indices of the jobs still to run.
std::vector<std::size_t> resolve_cached(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                        const std::filesystem::path& out_dir, std::vector<PointResult>& res);

// Makes the job's run folder afresh (runs::prepare: no output, partial output or not-finished mark
// of an earlier run) with its case.toml; returns the folder.
std::filesystem::path prepare_run_dir(const PointJob& job, const std::filesystem::path& out_dir);

// A run that may fail (a verification replicate) and did: marked failed with the error line of
// its log, recorded in not_finished.txt; returns false (nothing marked) for a job that may not fail.
bool mark_not_finished(const PointJob& job, PointResult& res, const std::filesystem::path& dir);

// The evaluator of `calibrate` on one machine: the jobs not in the cache run as child processes
// `exe lab <test> --case DIR/case.toml --out DIR/out --no-pictures --threads 1`, `workers` at once.
// Throws std::runtime_error listing the runs that failed (a run that may not fail and did not
// finish, or any run that was interrupted: those are recomputed by the next calibrate).
std::vector<PointResult> run_lab_jobs(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                      const std::filesystem::path& out_dir, int workers, const std::filesystem::path& exe);

// Throws one error listing the failed runs (the finished ones stay cached).
void throw_if_failed(const std::vector<std::string>& failed);

}  // namespace trench::calibration_pipeline
