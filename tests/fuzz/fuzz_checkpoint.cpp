// libFuzzer: the state-file reader (dem/checkpoint.cpp read_checkpoint). The fuzzer's bytes are
// the payload after a one-byte version choice; the harness adds the header (magic, version,
// length) and the right checksum, so that the fuzzer reaches the payload's parsing and the
// restore instead of stopping at the checksum. A small simulation set up like
// tests/dem/test_checkpoint.cpp receives the state.
//
// TRENCH_FUZZ_CHECKPOINT_SEEDS=DIR writes seed payloads (real state files of that set-up) to DIR
// and exits (scripts/fuzz.sh does so before fuzzing).
#include <random>

#include "dem/checkpoint.hpp"
#include "dem/hash.hpp"
#include "dem/walls.hpp"
#include "checkpoint_scene.hpp"
#include "fuzz_support.hpp"

namespace {

using fuzz_checkpoint_scene::setup;   // checkpoint_scene.hpp

std::string file_of(std::uint32_t version, std::string_view payload) {
  std::string out("TRENCHST", 8);
  const std::uint64_t len = payload.size();
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&len), 8);
  out.append(payload);
  const std::uint64_t sum = dem::fnv1a(payload, 1469598103934665603ULL);
  out.append(reinterpret_cast<const char*>(&sum), 8);
  return out;
}

void write_seeds(const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  for (int n : {0, 3, 40}) {
    dem::Simulation s;
    setup(s);
    std::mt19937_64 rng(n);
    std::uniform_real_distribution<double> u(0.1, 0.9);
    for (int i = 0; i < n; ++i)
      s.particles.add(i + 1, 0.6e-3, 2500, 0, dem::Vec3(0.01 * u(rng), 0.01 * u(rng), 0.03 * u(rng)), dem::Vec3(0, 0, -0.01));
    s.initialize();
    s.run(200);
    const std::string tmp = (fs::path(dir) / "state.bin").string();
    dem::write_checkpoint(tmp, "test", s, n ? "extra section" : "");
    std::ifstream f(tmp, std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(f)), {});
    fs::remove(tmp);
    // the harness's input: a version byte (0: version 2), then the payload
    std::ofstream(fs::path(dir) / ("state_" + std::to_string(n)), std::ios::binary)
        << '\0' << all.substr(20, all.size() - 28);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* d = std::getenv("TRENCH_FUZZ_CHECKPOINT_SEEDS")) {
    write_seeds(d);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint32_t version = (data[0] & 1) ? 1 : dem::kCheckpointVersion;
  const std::string file = file_of(version, std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  const std::string path = fuzz_support::put("state.bin", file);
  try {
    dem::Simulation s;
    setup(s);
    (void)dem::read_checkpoint(path, "test", s);
  } catch (const dem::CheckpointError&) {
  }
  return 0;
}
