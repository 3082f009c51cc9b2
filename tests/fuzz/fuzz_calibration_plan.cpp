// libFuzzer: the calibration plan reader (calibration/pipeline/calibrate.cpp load_calibration_plan), which also
// reads the base lab case and the layer parameters the plan names, and checks every design point.
#include "calibration/pipeline/calibrate.hpp"
#include "case_io/case_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/calibration/fuzz_plan.toml", data, size);
  try {
    (void)trench::calibration_pipeline::load_calibration_plan(path);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
