#pragma once
// `calibrate` under mpirun: rank 0 runs the pipeline (run_calibration) and hands the DEM runs that
// are not cached to ranks 1..N-1, one at a time each; a worker rank runs each in its own process
// (run_lab: the same code as the child process `lab <test>`, one thread, no pictures), its output
// in the run's log.txt. The same case files, hashes and cache as on one machine, so the same
// results (tests/apps/test_calibrate_mpi.sh).
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "calibration/pipeline/calibrate.hpp"

namespace trench::calibration_pipeline {

/// True when this process was started by mpirun (and the command is built with MPI).
bool launched_by_mpirun();

/// One lab test in this process: (test, case file, output folder) -> exit status (the command's
/// run_lab_aor / run_lab_shear).
using InProcessLab = std::function<int(const std::string& test, const std::string& case_path, const std::string& out_dir)>;

/// Under mpirun with more than one rank: the calibration as described above; on_start(how) and
/// on_done(calibration.json) are called on rank 0. Returns the exit status (0, or 1 when the
/// pipeline failed on rank 0, its error printed), or -1 when not under mpirun with several ranks
/// (then run it on one machine).
int run_calibration_under_mpi(const CalibrationPlan& plan, const std::filesystem::path& out, const PictureFn& pictures,
                              const InProcessLab& run_lab, const std::function<void(const std::string&)>& on_start,
                              const std::function<void(const nlohmann::ordered_json&)>& on_done);

}  // namespace trench::calibration_pipeline
