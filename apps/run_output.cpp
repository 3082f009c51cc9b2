#include "apps/run_output.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace trench {

RunOutput::RunOutput(fs::path final_dir) : final_(fs::absolute(std::move(final_dir))) {
  if (final_.filename().empty()) final_ = final_.parent_path();
  fs::create_directories(final_.parent_path());
  tmp_ = final_.parent_path() / ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(tmp_);
  if (!fs::create_directory(tmp_)) throw std::runtime_error("cannot create output folder " + tmp_.string());
}

RunOutput::~RunOutput() {
  if (!done_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void RunOutput::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(final_)) {
    old = final_.parent_path() / ("." + final_.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(final_, old);
  }
  fs::rename(tmp_, final_);
  if (!old.empty()) fs::remove_all(old, ec);
  done_ = true;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
    f << text;
    if (!f) throw std::runtime_error("write failed: " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace trench
