// libFuzzer: lab.csv of a recording (diagnosis::read_lab_csv, the reader load_recording and
// load_scalar_recording call, on calibration/csv.cpp). One execution parses only the fuzzed file,
// not the whole folder (which ran at about 370 executions a second, most of it in force.csv).
#include "diagnosis/recording.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("rec_lab/lab.csv", data, size);
  try {
    (void)diagnosis::read_lab_csv(path);
  } catch (const diagnosis::RecordingError&) {
  }
  return 0;
}
