// libFuzzer: recording.toml (diagnosis/recording.cpp). The bytes are the recording.toml of two
// folders: one with a valid force.csv and profiles.csv (load_recording), one with only a lab.csv
// (load_scalar_recording, the paper's field numbers).
#include "diagnosis/recording.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path trace = [] {
    const fs::path d = fuzz_support::scratch() / "rec_trace";
    fs::create_directories(d);
    for (const char* f : {"force.csv", "profiles.csv"})
      fs::copy_file(fuzz_support::scratch() / "cases/concealed/rec_01" / f, d / f, fs::copy_options::overwrite_existing);
    return d;
  }();
  static const fs::path scalar = [] {
    const fs::path d = fuzz_support::scratch() / "rec_scalar";
    fs::create_directories(d);
    fs::copy_file(fuzz_support::scratch() / "cases/field_paper/lab.csv", d / "lab.csv", fs::copy_options::overwrite_existing);
    return d;
  }();
  fuzz_support::put("rec_trace/recording.toml", data, size);
  fuzz_support::put("rec_scalar/recording.toml", data, size);
  try {
    if (diagnosis::is_scalar_recording(trace))
      (void)diagnosis::load_scalar_recording(trace);   // refused: a scalar recording takes no force.csv
    else
      (void)diagnosis::load_recording(trace);
  } catch (const diagnosis::RecordingError&) {
  }
  try {
    (void)diagnosis::load_scalar_recording(scalar);
  } catch (const diagnosis::RecordingError&) {
  }
  return 0;
}
