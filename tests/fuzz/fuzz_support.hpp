#pragma once
// Shared by the libFuzzer harnesses (issue #23): a private scratch copy of cases/ and meshes/
// (so that a case's relative references, such as base_case = "aor_25mm.toml" or
// mesh = "../meshes/x.stl", resolve as they do for the shipped files), and writing the fuzzer's
// bytes to a file there (every reader of the project takes a path).
//
// A harness calls the reader, catches the reader's documented error types (a clear error is the
// right answer to bad input) and lets anything else escape: an uncaught exception, a crash, a
// sanitizer report, a leak or a timeout is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fuzz_support {

namespace fs = std::filesystem;

// The scratch root, made once per process: <tmp>/trench-fuzz-<pid>/{cases,meshes}.
inline const fs::path& scratch() {
  static const fs::path root = [] {
    const char* shm = "/dev/shm";
    fs::path base = fs::is_directory(shm) ? fs::path(shm) : fs::temp_directory_path();
    fs::path r = base / ("trench-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    const fs::path src(TRENCH_SOURCE_DIR);
    for (const char* d : {"cases", "meshes"})
      fs::copy(src / d, r / d, fs::copy_options::recursive | fs::copy_options::skip_symlinks);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratch(), ec);
    });
    return r;
  }();
  return root;
}

// Writes the bytes to scratch()/rel (creating its folder) and returns the full path.
inline std::string put(const std::string& rel, const std::uint8_t* data, std::size_t size) {
  const fs::path p = scratch() / rel;
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) {
    std::fprintf(stderr, "fuzz_support: cannot write %s\n", p.c_str());
    std::abort();
  }
  return p.string();
}

inline std::string put(const std::string& rel, const std::string& text) {
  return put(rel, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace fuzz_support
