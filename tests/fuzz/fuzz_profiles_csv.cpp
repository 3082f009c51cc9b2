// libFuzzer: profiles.csv of a recording (diagnosis::read_profiles_csv, the reader load_recording
// calls, on calibration/csv.cpp). The stations it is checked against are those of a valid
// recording (cases/concealed/rec_01), read once: one execution parses only the fuzzed file, not
// the whole folder (which ran at about 370 executions a second, most of it in force.csv).
#include "diagnosis/recording.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const diagnosis::Conditions conditions =
      diagnosis::load_recording(fuzz_support::scratch() / "cases/concealed/rec_01").conditions;
  const std::string path = fuzz_support::put("rec_profiles/profiles.csv", data, size);
  try {
    (void)diagnosis::read_profiles_csv(path, conditions, "recording.toml [conditions] stations_m");
  } catch (const diagnosis::RecordingError&) {
  }
  return 0;
}
