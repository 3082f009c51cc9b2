// libFuzzer: the calibration plan reader (apps/calibrate.cpp load_calibration_plan), which also
// reads the base lab case and the layer parameters the plan names, and checks every design point.
#include "apps/calibrate.hpp"
#include "apps/case_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/calibration/fuzz_plan.toml", data, size);
  try {
    (void)trench::apps::load_calibration_plan(path);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
