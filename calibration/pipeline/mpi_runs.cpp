// `calibrate` under mpirun (calibration/pipeline/mpi_runs.hpp). Built with MPI only where the
// command is (TRENCH_HAVE_MPI); otherwise run_calibration_under_mpi always declines.
#include "calibration/pipeline/mpi_runs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "calibration/pipeline/lab_runs.hpp"

#ifdef TRENCH_HAVE_MPI
#include <mpi.h>
#endif

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;

bool launched_by_mpirun() {
#ifdef TRENCH_HAVE_MPI
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
#endif
  return false;
}

namespace {

#ifdef TRENCH_HAVE_MPI
// One job in this process (an MPI worker rank): the same case file, output folder and code
// (run_lab_aor / run_lab_shear, one thread, no pictures) as the child process `lab <test>`.
// Its output goes to the run's log.txt.
bool run_in_process(const PointJob& job, const CalibrationPlan& plan, const fs::path& out_dir, const InProcessLab& run_lab,
                    double& response) {
  const fs::path dir = prepare_run_dir(job, out_dir);
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  const int log = ::open((dir / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (log >= 0) {
    ::dup2(log, 1);
    ::dup2(log, 2);
    ::close(log);
  }
  bool ok = false;
  try {
    const std::string cs = (dir / "case.toml").string(), od = (dir / "out").string();
    const int rc = run_lab(plan.test, cs, od);
    ok = rc == 0 && fs::exists(dir / "out" / "summary.json");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(saved_out, 1);
  ::dup2(saved_err, 2);
  ::close(saved_out);
  ::close(saved_err);
  // (an envelope plan's strengths are read by rank 0 from the summary: here only that it is there)
  if (ok && !plan.envelope()) response = read_response(dir / "out" / "summary.json", plan);
  return ok;
}

constexpr int kTagJob = 1, kTagResult = 2, kTagStop = 3;

void send_string(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// Rank 0: hands the jobs that are not cached to the worker ranks, one at a time each, and
// gathers their responses. Results are in job order, whatever rank ran them.
std::vector<PointResult> mpi_dispatch(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                      const fs::path& out_dir, int size) {
  std::vector<PointResult> res(jobs.size());
  const std::vector<std::size_t> todo = resolve_cached(jobs, plan, out_dir, res);
  std::size_t next = 0, done = 0;
  std::vector<long long> on_rank(static_cast<std::size_t>(size), -1);
  std::vector<std::string> failed;
  auto hand_out = [&](int r) {
    if (next >= todo.size()) return;
    const std::size_t i = todo[next++];
    on_rank[static_cast<std::size_t>(r)] = static_cast<long long>(i);
    send_string(jobs[i].hash + "\n" + jobs[i].case_text, r, kTagJob);
  };
  for (int r = 1; r < size; ++r) hand_out(r);
  while (done < todo.size()) {
    double msg[3];   // ok, response, wall seconds
    MPI_Status st;
    MPI_Recv(msg, 3, MPI_DOUBLE, MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &st);
    const int r = st.MPI_SOURCE;
    const std::size_t i = static_cast<std::size_t>(on_rank[static_cast<std::size_t>(r)]);
    ++done;
    res[i].wall_seconds = msg[2];
    if (msg[0] != 1.0) {
      if (mark_not_finished(jobs[i], res[i], out_dir / res[i].run_dir)) {
        hand_out(r);
        continue;
      }
      failed.push_back(jobs[i].label + " (rank " + std::to_string(r) + ", see " + (out_dir / res[i].run_dir / "log.txt").string() + ")");
    } else {
      res[i].response = msg[1];
      res[i].responses = {msg[1]};
      // an envelope plan's strengths: from the run's summary (the cache folder all ranks share)
      if (plan.envelope()) read_responses(out_dir / res[i].run_dir / "out" / "summary.json", plan, res[i]);
      std::fprintf(stderr, "calibrate: [%zu/%zu] %s: %s (%.0f s, rank %d)\n", done, todo.size(), jobs[i].label.c_str(),
                   response_text(res[i], plan).c_str(), res[i].wall_seconds, r);
    }
    hand_out(r);
  }
  throw_if_failed(failed);
  return res;
}

// Worker ranks: run jobs until told to stop.
void mpi_worker(const CalibrationPlan& plan, const fs::path& out_dir, const InProcessLab& run_lab) {
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::string buf(static_cast<std::size_t>(n), '\0');
    MPI_Recv(buf.data(), n, MPI_CHAR, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == kTagStop) return;
    const auto nl = buf.find('\n');
    PointJob job;
    job.hash = buf.substr(0, nl);
    job.case_text = buf.substr(nl + 1);
    const auto t0 = std::chrono::steady_clock::now();
    double response = 0;
    const bool ok = run_in_process(job, plan, out_dir, run_lab, response);
    double msg[3] = {ok ? 1.0 : 0.0, response, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
    MPI_Send(msg, 3, MPI_DOUBLE, 0, kTagResult, MPI_COMM_WORLD);
  }
}
#endif

}  // namespace

int run_calibration_under_mpi(const CalibrationPlan& plan, const fs::path& out, const PictureFn& pictures,
                              const InProcessLab& run_lab, const std::function<void(const std::string&)>& on_start,
                              const std::function<void(const nlohmann::ordered_json&)>& on_done) {
#ifdef TRENCH_HAVE_MPI
  // Under mpirun: rank 0 runs the pipeline and hands the DEM runs to ranks 1..N-1, one at a time
  // each (the same case files, hashes and cache as on one machine, so the same results); DIR must
  // be on a file system all ranks share.
  if (launched_by_mpirun()) {
    MPI_Init(nullptr, nullptr);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1) {
      int rc = 0;
      if (rank == 0) {
        on_start("on " + std::to_string(size - 1) + " MPI worker rank(s)");
        try {
          on_done(run_calibration(plan, out, [&](const std::vector<PointJob>& jobs) { return mpi_dispatch(jobs, plan, out, size); },
                                  pictures));
        } catch (const std::exception& e) {
          std::fprintf(stderr, "error: %s\n", e.what());
          rc = 1;
        }
        for (int r = 1; r < size; ++r) send_string("", r, kTagStop);
      } else {
        mpi_worker(plan, out, run_lab);
      }
      MPI_Finalize();
      return rc;
    }
    MPI_Finalize();
  }
#else
  (void)plan, (void)out, (void)pictures, (void)run_lab, (void)on_start, (void)on_done;
#endif
  return -1;
}

}  // namespace trench::calibration_pipeline
