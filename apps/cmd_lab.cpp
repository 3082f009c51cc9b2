#include "apps/cmd_lab.hpp"

#include "apps/cmd_scene.hpp"   // exit_code()
#include "apps/lab_pictures.hpp"
#include "lab/job/lab_job.hpp"

namespace trench::apps {

namespace {
template <class Report>
jobs::LabPictureFiles files_of(LabPictures (*draw)(const std::filesystem::path&, const Report&, const std::string&),
                               const std::filesystem::path& dir, const Report& rep, const std::string& title) {
  const LabPictures p = draw(dir, rep, title);
  return {p.files, p.skipped};
}
}  // namespace

int run_lab_aor(const std::string& case_path, const std::string& out_dir, int threads, bool pictures) {
  jobs::AorPictureFn draw;
  if (pictures)
    draw = [](const std::filesystem::path& d, const lab::AorReport& r, const std::string& t) { return files_of(draw_aor_pictures, d, r, t); };
  return jobs::run_lab_aor_job(case_path, out_dir, threads, draw);
}

int run_lab_shear(const std::string& case_path, const std::string& out_dir, int threads, bool pictures) {
  jobs::ShearPictureFn draw;
  if (pictures)
    draw = [](const std::filesystem::path& d, const lab::ShearReport& r, const std::string& t) {
      return files_of(draw_shear_pictures, d, r, t);
    };
  return jobs::run_lab_shear_job(case_path, out_dir, threads, draw);
}

void register_lab(CLI::App& app) {
  auto* lab = app.add_subcommand("lab", "Virtual lab tests: angle of repose (aor), direct shear (shear), direct tension (tension)");
  lab->require_subcommand(1);
  for (const char* kind : {"aor", "shear", "tension"}) {
    const std::string k = kind;
    auto* sub = lab->add_subcommand(k, k == "aor"     ? "Angle of repose by the lifted-cylinder method"
                                       : k == "shear" ? "Direct shear test with a servo-controlled platen"
                                                      : "Direct tension test of a bonded specimen (gripped bands pulled apart)");
    auto* case_path = new std::string;
    auto* out = new std::string("out/lab_" + k);
    auto* threads = new int(0);
    auto* pictures = new bool(true);
    sub->add_option("--case", *case_path, "lab case file (TOML: [lab] and [lab." + k + "])")->required()->check(CLI::ExistingFile);
    sub->add_option("--out", *out, "output folder (written atomically)");
    sub->add_option("--threads", *threads, "override lab.threads")->check(CLI::Range(1, 256));
    if (k != "tension") sub->add_flag("--no-pictures{false}", *pictures, "skip the PNG");
    sub->callback([=] {
      if (k == "tension") {
        exit_code() = jobs::run_lab_tension_job(*case_path, *out, *threads);
        return;
      }
      if (*pictures) lab_reexec_under_xvfb_if_needed();
      exit_code() = k == "aor" ? run_lab_aor(*case_path, *out, *threads, *pictures)
                               : run_lab_shear(*case_path, *out, *threads, *pictures);
    });
  }
}

}  // namespace trench::apps
