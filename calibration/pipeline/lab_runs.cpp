#include "calibration/pipeline/lab_runs.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;

namespace {

nlohmann::json parse_summary(const fs::path& summary) {
  std::ifstream f(summary);
  return nlohmann::json::parse(f);
}

// summary.json's number `key` (at.empty()) or `key`'s number at `at` (a shear strength at a stress).
double number_in(const nlohmann::json& j, const fs::path& summary, const std::string& key, const std::string& at) {
  if (!j.contains(key)) throw std::runtime_error(summary.string() + ": no '" + key + "'");
  const nlohmann::json& v = at.empty() ? j[key] : (j[key].is_object() ? j[key].value(at, nlohmann::json()) : nlohmann::json());
  if (!v.is_number()) throw std::runtime_error(summary.string() + ": no number '" + key + (at.empty() ? "" : "' at '" + at) + "'");
  return v.get<double>();
}

}  // namespace

double read_response(const fs::path& summary, const CalibrationPlan& plan) {
  return number_in(parse_summary(summary), summary, plan.response, plan.response_at);
}

void read_responses(const fs::path& summary, const CalibrationPlan& plan, PointResult& r) {
  const nlohmann::json j = parse_summary(summary);
  r.responses.clear();
  if (!plan.envelope()) {
    r.response = number_in(j, summary, plan.response, plan.response_at);
    r.responses = {r.response};
    return;
  }
  for (const auto& at : plan.envelope_keys) r.responses.push_back(number_in(j, summary, plan.response, at));
  r.response = std::nan("");
}

std::string response_text(const PointResult& r, const CalibrationPlan& plan) {
  char b[64];
  if (!plan.envelope()) {
    std::snprintf(b, sizeof b, "%.6g", r.response);
    return plan.response + " = " + b;
  }
  std::string v, at;
  for (std::size_t m = 0; m < r.responses.size() && m < plan.envelope_keys.size(); ++m) {
    std::snprintf(b, sizeof b, "%.4g", r.responses[m]);
    v += (m ? " / " : "") + std::string(b);
    at += (m ? " / " : "") + plan.envelope_keys[m];
  }
  return plan.response + " = " + v + " at " + at + " kPa";
}

namespace {

fs::path run_dir_of(const PointJob& job, const fs::path& out_dir) { return out_dir / "runs" / job.hash; }

// A cached run's outcome into its result (and the line calibrate prints for it).
void take_cached(const PointJob& job, const runs::CacheEntry& c, const CalibrationPlan& plan, const fs::path& dir,
                 PointResult& r) {
  r.cached = true;
  if (c.state == runs::CacheState::finished) {
    read_responses(dir / "out" / "summary.json", plan, r);
    std::fprintf(stderr, "calibrate: %s: %s (cached, %s)\n", job.label.c_str(), response_text(r, plan).c_str(), r.run_dir.c_str());
  } else {
    // a verification replicate that did not finish before: not re-run, left out of its mean again
    r.error = c.error;
    r.failed = true;
    std::fprintf(stderr, "calibrate: %s did not finish before (cached, %s), left out of its mean: %s\n", job.label.c_str(),
                 r.run_dir.c_str(), r.error.c_str());
  }
}

}  // namespace

std::vector<std::size_t> resolve_cached(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                        const fs::path& out_dir, std::vector<PointResult>& res) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const fs::path dir = run_dir_of(jobs[i], out_dir);
    res[i].run_dir = fs::relative(dir, out_dir).string();
    const runs::CacheEntry c = runs::look_up(dir, jobs[i].may_fail);
    if (c.state == runs::CacheState::none) todo.push_back(i);
    else take_cached(jobs[i], c, plan, dir, res[i]);
  }
  return todo;
}

fs::path prepare_run_dir(const PointJob& job, const fs::path& out_dir) {
  const fs::path dir = run_dir_of(job, out_dir);
  runs::prepare(dir, job.case_text);
  return dir;
}

bool mark_not_finished(const PointJob& job, PointResult& res, const fs::path& dir) {
  if (!job.may_fail) return false;
  res.failed = true;
  res.error = runs::record_not_finished(dir);
  std::fprintf(stderr, "calibrate: %s did not finish, left out of its mean: %s (%s)\n", job.label.c_str(), res.error.c_str(),
               (dir / "log.txt").c_str());
  return true;
}

void throw_if_failed(const std::vector<std::string>& failed) {
  if (failed.empty()) return;
  std::string m = "calibrate: " + std::to_string(failed.size()) + " DEM run(s) failed:";
  for (const auto& f : failed) m += "\n  " + f;
  throw std::runtime_error(m + "\n(the runs that finished are cached: rerun the same command to go on)");
}

std::vector<PointResult> run_lab_jobs(const std::vector<PointJob>& jobs, const CalibrationPlan& plan, const fs::path& out_dir,
                                      int workers, const fs::path& exe) {
  std::vector<PointResult> res(jobs.size());
  std::vector<runs::CachedJob> cj;
  for (const auto& job : jobs) {
    const fs::path dir = run_dir_of(job, out_dir);
    cj.push_back({job.label, dir, job.case_text,
                  {"lab", plan.test, "--case", (dir / "case.toml").string(), "--out", (dir / "out").string(), "--no-pictures",
                   "--threads", "1"},
                  1.0, job.may_fail});
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < jobs.size(); ++i) res[i].run_dir = fs::relative(cj[i].dir, out_dir).string();
  std::vector<runs::CachedRun> rr = runs::resolve_cached(cj, todo, [&](std::size_t i, const runs::CachedRun& r, const std::string&) {
    runs::CacheEntry c;
    c.state = r.state == runs::RunState::finished ? runs::CacheState::finished : runs::CacheState::not_finished;
    c.error = r.error;
    take_cached(jobs[i], c, plan, cj[i].dir, res[i]);
  });
  std::vector<std::string> failed;
  runs::run_pending(exe, cj, todo, workers, rr, [&](std::size_t i, const runs::CachedRun& r, const std::string& progress) {
    const fs::path& dir = cj[i].dir;
    res[i].wall_seconds = r.wall_seconds;
    if (r.state == runs::RunState::not_finished) {
      res[i].failed = true;
      res[i].error = r.error;
      std::fprintf(stderr, "calibrate: %s did not finish, left out of its mean: %s (%s)\n", jobs[i].label.c_str(), r.error.c_str(),
                   (dir / "log.txt").c_str());
      return;
    }
    if (r.state == runs::RunState::failed) {
      failed.push_back(jobs[i].label + " (" + (r.interrupted ? "interrupted, " : "") + "see " + (dir / "log.txt").string() + ")");
      std::fprintf(stderr, "calibrate: %s %s (%s)\n", jobs[i].label.c_str(), r.interrupted ? "INTERRUPTED" : "FAILED", (dir / "log.txt").c_str());
      return;
    }
    read_responses(dir / "out" / "summary.json", plan, res[i]);
    std::fprintf(stderr, "calibrate: %s: %s %s\n", jobs[i].label.c_str(), response_text(res[i], plan).c_str(), progress.c_str());
  });
  throw_if_failed(failed);
  return res;
}

}  // namespace trench::calibration_pipeline
