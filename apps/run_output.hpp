#pragma once
// One folder per run, written under a temporary name and moved into place only when complete
// (DESIGN.md §6): a crash or Ctrl-C never leaves a half-written folder under the final name.
#include <filesystem>
#include <string>

namespace trench {

class RunOutput {
 public:
  explicit RunOutput(std::filesystem::path final_dir);
  ~RunOutput();   // removes the temporary folder if commit() was not called
  const std::filesystem::path& dir() const { return tmp_; }   // write here
  std::filesystem::path file(const std::string& name) const { return tmp_ / name; }
  const std::filesystem::path& final_dir() const { return final_; }
  void commit();   // replaces final_dir atomically (an older run there is removed)

 private:
  std::filesystem::path final_, tmp_;
  bool done_ = false;
};

// Writes text to path through a temporary file and a rename.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace trench
