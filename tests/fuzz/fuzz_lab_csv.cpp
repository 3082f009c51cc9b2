// libFuzzer: lab.csv of a recording (diagnosis/recording.cpp, on calibration/csv.cpp). The other
// files of the folder are those of a valid recording (cases/concealed/rec_01, plus the field
// paper's lab.csv where lab.csv is not the fuzzed file).
#include "diagnosis/recording.hpp"
#include "fuzz_support.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = fuzz_support::scratch() / "rec_lab";
    fs::create_directories(d);
    for (const char* f : {"recording.toml", "force.csv", "profiles.csv"})
      fs::copy_file(fuzz_support::scratch() / "cases/concealed/rec_01" / f, d / f, fs::copy_options::overwrite_existing);
    fs::copy_file(fuzz_support::scratch() / "cases/field_paper/lab.csv", d / "lab.csv", fs::copy_options::overwrite_existing);
    return d;
  }();
  fuzz_support::put("rec_lab/lab.csv", data, size);
  try {
    (void)diagnosis::load_recording(dir);
  } catch (const diagnosis::RecordingError&) {
  }
  return 0;
}
