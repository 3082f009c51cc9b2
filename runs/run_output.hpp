#pragma once
// One folder per run, written under a temporary name and moved into place only when complete
// (DESIGN.md §6): a crash or Ctrl-C never leaves a half-written folder under the final name.
//
// File-system safety (issue #23):
// - a folder this program writes is marked by a file `.trench-simulation-run`; an existing
//   output folder is replaced only when it is a run of this program (the marker, or for runs of
//   older versions a summary.json, diagnosis.json, validation.json or calibration.json) or empty; anything else is refused with a clear error and left
//   alone;
// - the output folder's parent is checked for writing (a probe file) before any work starts;
// - every file is written to a temporary name, flushed and closed with its errors checked (a full
//   disk is reported with the system's reason, the temporary file removed), then renamed;
// - the commit moves an older run aside, moves the new one in and only then removes the old one:
//   at every instant one complete run is under the final name (or the old one under its aside
//   name, if the machine stops between the two renames).
#include <filesystem>
#include <string>

namespace trench {

class RunOutput {
 public:
  explicit RunOutput(std::filesystem::path final_dir);   // throws std::runtime_error (see above)
  ~RunOutput();   // removes the temporary folder if commit() was not called
  const std::filesystem::path& dir() const { return tmp_; }   // write here
  std::filesystem::path file(const std::string& name) const { return tmp_ / name; }
  const std::filesystem::path& final_dir() const { return final_; }
  void commit();   // replaces final_dir (an older run there is removed once the new one is in place)

 private:
  std::filesystem::path final_, tmp_;
  bool done_ = false;
};

// Writes text to path through a temporary file and a rename; throws std::runtime_error naming the
// file and the system's reason (e.g. "No space left on device"); the target is untouched then.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

// The marker file's name and the checks above, for commands that manage their folders themselves.
inline constexpr const char* kRunMarker = ".trench-simulation-run";
void mark_run_folder(const std::filesystem::path& dir);
// true: `dir` does not exist, is an empty folder, or is a run folder of this program.
bool replaceable_output(const std::filesystem::path& dir);
// Throws a clear error unless replaceable_output(dir); `what` names the option ("--out").
void check_output_target(const std::filesystem::path& dir, const std::string& what = "--out");
// Creates `dir` (and parents) and writes, flushes and removes a probe file in it; throws a clear
// error when the folder cannot be created or written.
void ensure_writable_folder(const std::filesystem::path& dir);
// Moves `work` to `final_dir`, replacing an older run there as described above.
void commit_folder(const std::filesystem::path& work, const std::filesystem::path& final_dir);

}  // namespace trench
