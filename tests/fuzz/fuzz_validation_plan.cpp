// libFuzzer: the validation plan reader (validation/plan.cpp load_validation_plan), which also
// reads the trench and lab cases it names and derives every run's case text.
#include "case_io/case_reader.hpp"
#include "validation/validate.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/validation/fuzz_plan.toml", data, size);
  try {
    (void)trench::validation::load_validation_plan(path);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
