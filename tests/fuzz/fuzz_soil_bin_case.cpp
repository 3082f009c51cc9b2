// libFuzzer: the soil-bin case reader (case_io/soil_bin_case.cpp, `trench-simulation soil-bin`).
#include "case_io/soil_bin_case.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/fuzz_soil_bin.toml", data, size);
  try {
    trench::cases::SoilBinCase c;
    trench::cases::load_soil_bin_case(path, c);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
