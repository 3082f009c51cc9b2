#include "apps/cmd_trench.hpp"
#include "apps/xvfb_reexec.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "apps/cmd_scene.hpp"   // exit_code()
#include "apps/trench_pictures.hpp"
#include "case_io/trench_case.hpp"
#include "trench_embedded_cases.hpp"

namespace fs = std::filesystem;

namespace trench::apps {

namespace {

std::vector<std::string>& command_line() {
  static std::vector<std::string> v;
  return v;
}

// No X display: re-exec this very command under `xvfb-run -a` when it is installed (once: the
// variable TRENCH_UNDER_XVFB marks the child), else fail with what to do.
void ensure_display() {
  std::string why;
  if (pictures_display_available(&why)) return;
  std::string why_not;
  reexec_under_xvfb("run", why, why_not);   // returns only when it could not re-run
  throw std::runtime_error("no X display for the offscreen pictures (" + why + "; " + why_not +
                           "). Install Xvfb (apt-get install xvfb) so the command re-runs itself under xvfb-run -a, "
                           "set DISPLAY, or pass --no-pictures.");
}

using cases::read_text;

}  // namespace

TrenchJob new_trench_job() {
  TrenchJob job;
  job.default_mesh_stl = {embedded::shovel_stl, static_cast<std::size_t>(embedded::shovel_stl_size)};
  job.ensure_display = ensure_display;
  job.make_pictures = [](const fs::path& dir, const coupling::TrenchBin& bin, int w, int h, const std::string& series) {
    return std::make_unique<TrenchPictures>(dir, bin, w, h, series);
  };
  return job;
}

void set_command_line(int argc, char** argv) {
  command_line().assign(argv, argv + argc);
}

int run_trench(const TrenchOptions& o) {
  TrenchJob job = new_trench_job();
  if (!o.case_path.empty()) {
    job.source = read_text(o.case_path);
    cases::load_trench_case(o.case_path, job.c);
  } else {
    job.source = embedded::trench_default_case;
    cases::load_trench_case_text(job.source, "(embedded default case cases/trench_default.toml)", fs::current_path().string(),
                                 job.c);
  }
  if (!o.mesh_path.empty()) job.c.mesh = o.mesh_path;
  if (o.threads > 0) job.c.spec.threads = o.threads;
  job.out_dir = o.out_dir;
  job.resume = o.resume;
  job.pictures = o.pictures;
  job.stop_after_steps = o.stop_after_steps;
  job.allow_large = o.allow_large;
  job.parallel_min = o.parallel_min;
  job.raise_at_output = o.raise_at_output;
  return run_trench_job(job);
}

void register_trench(CLI::App& app) {
  auto* sub = app.add_subcommand("run", "Trench run: drive the shovel through the soil bin (default: the embedded "
                                        "cases/trench_default.toml with the default shovel)");
  auto* o = new TrenchOptions;
  sub->add_option("--case", o->case_path, "trench case file (TOML); default: the embedded default case")->check(CLI::ExistingFile);
  sub->add_option("--mesh", o->mesh_path, "tool mesh (STL, ...), overrides [tool] mesh")->check(CLI::ExistingFile);
  sub->add_option("--out", o->out_dir, "output folder (committed when the run completes)");
  sub->add_flag("--resume", o->resume, "continue an interrupted run from DIR.partial/checkpoint.bin");
  sub->add_option("--threads", o->threads, "override [soil_bin] threads")->check(CLI::Range(1, 256));
  sub->add_flag("--no-pictures{false}", o->pictures, "skip PNGs and ParaView files (no X display needed)");
  sub->add_flag("--allow-large", o->allow_large,
                "build the soil bin even when its estimated memory exceeds the memory available (see the estimate printed)");
  sub->callback([o] { exit_code() = run_trench(*o); });
}

}  // namespace trench::apps
