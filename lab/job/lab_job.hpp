#pragma once
// The lab jobs behind `trench-simulation lab aor|shear|tension` (and the in-process runs of `calibrate`
// under MPI): a lab case file to its run folder, written atomically (runs/run_output.hpp).
//
//   aor:   DIR/summary.json, DIR/surface.csv (surface points per plane and flank, with the fit
//          window), DIR/flanks.csv (one fitted line per flank), DIR/case.toml (lab/aor.hpp)
//   shear: DIR/summary.json, DIR/shear_<kPa>kPa.csv per normal stress, DIR/case.toml
//          (lab/shear.hpp); summary.json's shear_strength_kPa is keyed by the stress ("%g")
//   tension: DIR/summary.json (tensile_strength_kPa, strain_at_peak, bonds, failure plane, the
//          closed-form bound, settings), DIR/tension.csv (one row per record), DIR/case.toml
//          (lab/tension.hpp); no pictures
//
// The pictures are the caller's (they need VTK; apps/lab_pictures.hpp draws them): an empty
// function draws none and the summary says "--no-pictures". Progress lines go to stderr.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "lab/aor.hpp"
#include "lab/shear.hpp"
#include "lab/tension.hpp"

namespace trench::jobs {

struct LabPictureFiles {
  std::vector<std::string> files;   // written, relative to the folder
  std::string skipped;              // why nothing was drawn (empty when drawn)
};
using AorPictureFn = std::function<LabPictureFiles(const std::filesystem::path&, const lab::AorReport&, const std::string& title)>;
using ShearPictureFn = std::function<LabPictureFiles(const std::filesystem::path&, const lab::ShearReport&, const std::string& title)>;

// Return 0 on success; throw CaseError / LabError / std::exception on failure (the folder is then
// not written). threads > 0 overrides the case's [lab] threads.
int run_lab_aor_job(const std::string& case_path, const std::string& out_dir, int threads, const AorPictureFn& pictures);
int run_lab_shear_job(const std::string& case_path, const std::string& out_dir, int threads, const ShearPictureFn& pictures);
int run_lab_tension_job(const std::string& case_path, const std::string& out_dir, int threads);

}  // namespace trench::jobs
