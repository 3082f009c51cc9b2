// libFuzzer: the lab case reader (case_io/lab_case.cpp, `trench-simulation lab aor|shear`).
#include "case_io/lab_case.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/lab/fuzz_lab.toml", data, size);
  try {
    trench::cases::LabCase c;
    trench::cases::load_lab_case(path, c);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
