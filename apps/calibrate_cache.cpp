#include "apps/calibrate_cache.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>


namespace trench::apps {

namespace fs = std::filesystem;

double read_response(const fs::path& summary, const CalibrationPlan& plan) {
  std::ifstream f(summary);
  const nlohmann::json j = nlohmann::json::parse(f);
  const std::string& key = plan.response;
  if (!j.contains(key)) throw std::runtime_error(summary.string() + ": no '" + key + "'");
  const nlohmann::json& v = plan.response_at.empty() ? j[key] : j[key].value(plan.response_at, nlohmann::json());
  if (!v.is_number())
    throw std::runtime_error(summary.string() + ": no number '" + key + (plan.response_at.empty() ? "" : "' at '" + plan.response_at) + "'");
  return v.get<double>();
}

std::vector<std::size_t> resolve_cached(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                        const fs::path& out_dir, std::vector<PointResult>& res) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const fs::path dir = out_dir / "runs" / jobs[i].hash;
    res[i].run_dir = fs::relative(dir, out_dir).string();
    if (fs::exists(dir / "out" / "summary.json")) {
      res[i].response = read_response(dir / "out" / "summary.json", plan);
      res[i].cached = true;
      std::fprintf(stderr, "calibrate: %s: %s = %.6g (cached, %s)\n", jobs[i].label.c_str(), plan.response.c_str(),
                   res[i].response, res[i].run_dir.c_str());
    } else if (const auto e = jobs[i].may_fail ? recorded_not_finished(dir) : std::nullopt) {
      // a verification replicate that did not finish before: not re-run, left out of its mean again
      res[i].error = *e;
      res[i].failed = true;
      res[i].cached = true;
      std::fprintf(stderr, "calibrate: %s did not finish before (cached, %s), left out of its mean: %s\n", jobs[i].label.c_str(),
                   res[i].run_dir.c_str(), res[i].error.c_str());
    } else {
      todo.push_back(i);
    }
  }
  return todo;
}

fs::path prepare_run_dir(const PointJob& job, const fs::path& out_dir) {
  const fs::path dir = out_dir / "runs" / job.hash;
  fs::create_directories(dir);
  fs::remove_all(dir / "out");
  fs::remove_all(dir / "out.partial");
  fs::remove(dir / kNotFinished);
  std::ofstream f(dir / "case.toml");
  f << job.case_text;
  if (!f) throw std::runtime_error((dir / "case.toml").string() + ": cannot write");
  return dir;
}

bool mark_not_finished(const PointJob& job, PointResult& res, const fs::path& dir) {
  if (!job.may_fail) return false;
  res.failed = true;
  res.error = record_not_finished(dir);
  std::fprintf(stderr, "calibrate: %s did not finish, left out of its mean: %s (%s)\n", job.label.c_str(), res.error.c_str(),
               (dir / "log.txt").c_str());
  return true;
}

}  // namespace trench::apps
