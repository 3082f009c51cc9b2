// libFuzzer: the trench case reader (case_io/trench_case.cpp, `trench-simulation run`).
#include "case_io/trench_case.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/fuzz_trench.toml", data, size);
  try {
    trench::cases::TrenchCase c;
    trench::cases::load_trench_case(path, c);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
