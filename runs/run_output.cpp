#include "runs/run_output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace trench {

namespace {

std::string reason(int err) { return std::strerror(err); }

// Writes all of `text` to `path` (created or truncated) with POSIX calls, so that every failure,
// the one of close() on a full disk included, is seen with its errno. Returns 0 or the errno.
int write_all(const fs::path& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno;
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return e;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int e = errno;
    ::close(fd);
    return e;
  }
  if (::close(fd) != 0) return errno;
  return 0;
}

}  // namespace

void mark_run_folder(const fs::path& dir) { write_file_atomic(dir / kRunMarker, "trench-simulation run folder\n"); }

bool replaceable_output(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (ec || !fs::exists(st)) return true;
  if (!fs::is_directory(st)) return false;
  if (fs::is_empty(dir, ec) && !ec) return true;
  if (fs::exists(dir / kRunMarker, ec)) return true;
  // folders written before the marker: the result file of one of the commands
  for (const char* f : {"summary.json", "diagnosis.json", "validation.json", "calibration.json"})
    if (fs::exists(dir / f, ec)) return true;
  return false;
}

void check_output_target(const fs::path& dir, const std::string& what) {
  if (replaceable_output(dir)) return;
  std::error_code ec;
  const bool is_dir = fs::is_directory(fs::symlink_status(dir, ec));
  throw std::runtime_error(what + " " + dir.string() + ": " +
                           (is_dir ? "a folder that is not a run of trench-simulation (no " + std::string(kRunMarker) +
                                         " or a summary.json, diagnosis.json, validation.json or calibration.json in it) already exists there"
                                   : std::string("a file that is not a folder already exists there")) +
                           "; it is left alone: choose another output folder, or move it away yourself");
}

void ensure_writable_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
  const fs::path probe = dir / (".write-probe-" + std::to_string(::getpid()));
  const int e = write_all(probe, "probe\n");
  fs::remove(probe, ec);
  if (e) throw std::runtime_error("cannot write in the output folder " + dir.string() + ": " + reason(e));
}

void commit_folder(const fs::path& work, const fs::path& final_dir) {
  std::error_code ec;
  if (!final_dir.parent_path().empty()) {
    fs::create_directories(final_dir.parent_path(), ec);
    if (ec) throw std::runtime_error("cannot create " + final_dir.parent_path().string() + ": " + ec.message());
  }
  check_output_target(final_dir);   // it may have appeared while the run was going
  fs::path old;
  if (fs::exists(fs::symlink_status(final_dir, ec))) {
    old = final_dir.parent_path() / ("." + final_dir.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(final_dir, old, ec);
    if (ec)
      throw std::runtime_error("cannot move the older run " + final_dir.string() + " aside: " + ec.message() +
                               "; the new run stays complete in " + work.string());
  }
  fs::rename(work, final_dir, ec);
  if (ec) {
    const std::string why = ec.message();
    if (!old.empty()) fs::rename(old, final_dir, ec);   // put the older run back
    throw std::runtime_error("cannot move the finished run " + work.string() + " to " + final_dir.string() + ": " + why +
                             "; the new run stays complete in " + work.string());
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

RunOutput::RunOutput(fs::path final_dir) : final_(fs::absolute(std::move(final_dir))) {
  if (final_.filename().empty()) final_ = final_.parent_path();
  check_output_target(final_);
  ensure_writable_folder(final_.parent_path());
  tmp_ = final_.parent_path() / ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  if (!fs::create_directory(tmp_, ec) || ec)
    throw std::runtime_error("cannot create output folder " + tmp_.string() + (ec ? ": " + ec.message() : ""));
  mark_run_folder(tmp_);
}

RunOutput::~RunOutput() {
  if (!done_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void RunOutput::commit() {
  commit_folder(tmp_, final_);
  done_ = true;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".tmp";
  const int e = write_all(tmp, text);
  if (e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + ": " + reason(e) +
                             (e == ENOSPC || e == EDQUOT ? " (the disk is full; earlier files are untouched)" : ""));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + why);
  }
}

}  // namespace trench
