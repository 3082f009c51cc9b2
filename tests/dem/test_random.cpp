// The packings' generator (dem/random.hpp): a seed selects an independent stream.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <unordered_map>
#include <vector>

#include "dem/random.hpp"

namespace {

using dem::PackingRng;

// First n outputs of a generator.
template <class G>
std::vector<std::uint64_t> draws(G g, std::size_t n) {
  std::vector<std::uint64_t> v(n);
  for (auto& x : v) x = g.next();
  return v;
}

// The seeding used before: start = seed * increment + c, so seed s + k starts k draws later.
struct OldSeeding {
  std::uint64_t s;
  explicit OldSeeding(std::uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ULL + 0xD1B54A32D192ED03ULL) {}
  std::uint64_t next() { return dem::mix64(s += 0x9E3779B97F4A7C15ULL); }
};

// How many of b's values occur in a.
std::size_t shared(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  std::unordered_map<std::uint64_t, int> in;
  for (auto x : a) in[x] = 1;
  std::size_t n = 0;
  for (auto x : b) n += in.count(x);
  return n;
}

}  // namespace

TEST_CASE("packing generator: the same seed and domain repeat the stream", "[dem][random]") {
  CHECK(draws(PackingRng(42, PackingRng::kSoilBin), 1000) == draws(PackingRng(42, PackingRng::kSoilBin), 1000));
}

TEST_CASE("packing generator: the old seeding made nearby seeds shifted copies", "[dem][random]") {
  // The defect the new seeding removes, shown on the old one: seed 1001's first 5000 numbers are
  // seed 1's numbers 1001 ... 6000.
  const auto a = draws(OldSeeding(1), 6000), b = draws(OldSeeding(1001), 5000);
  CHECK(shared(a, b) == 5000);
  CHECK(b.front() == a[1000]);
}

TEST_CASE("packing generator: streams of the seeds the project uses share no number", "[dem][random]") {
  // Seeds as validate (1 + 1000 r), diagnose's replicates (1 + 500 + 1000 (j - 1)), calibrate's
  // design points (base + i) and lab verifications (base + 8000 + 10000 r) pick them; a soil bin
  // draws about five numbers a particle, so 20,000 covers 4,000 particles.
  std::set<std::uint64_t> seeds;   // (8001 is both 1 + 1000 r and 8001 + 10000 r: one stream)
  for (std::uint64_t r = 0; r < 16; ++r) seeds.insert(1 + 1000 * r);
  for (std::uint64_t j = 1; j < 16; ++j) seeds.insert(501 + 1000 * (j - 1));
  for (std::uint64_t i = 2; i < 30; ++i) seeds.insert(i);
  for (std::uint64_t r = 0; r < 4; ++r) seeds.insert(8001 + 10000 * r);
  const std::size_t n = 20000;
  std::unordered_map<std::uint64_t, std::uint64_t> owner;
  std::size_t collisions = 0;
  for (auto s : seeds)
    for (auto x : draws(PackingRng(s, PackingRng::kSoilBin), n))
      if (!owner.emplace(x, s).second) ++collisions;
  // 64-bit outputs: a chance collision among 1.3e6 values has probability ~1e-7.
  CHECK(collisions == 0);
}

TEST_CASE("packing generator: one seed in two domains gives unrelated streams", "[dem][random]") {
  const auto a = draws(PackingRng(7, PackingRng::kSoilBin), 50000), b = draws(PackingRng(7, PackingRng::kLab), 50000);
  CHECK(shared(a, b) == 0);
}

TEST_CASE("packing generator: uniform and normal draws have their moments", "[dem][random]") {
  PackingRng g(3, PackingRng::kLab);
  const int n = 200000;
  double su = 0, lo = 1, hi = 0, sn = 0, sn2 = 0, sn4 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = g.uniform();
    su += u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  for (int i = 0; i < n; ++i) {
    const double z = g.normal();
    sn += z;
    sn2 += z * z;
    sn4 += z * z * z * z;
  }
  CHECK(lo >= 0.0);
  CHECK(hi < 1.0);
  // Means within 5 standard errors: uniform sd 1/sqrt 12, normal 1; the normal's variance (sd of
  // z^2 is sqrt 2) and fourth moment 3 (sd of z^4 is sqrt 96).
  CHECK(std::abs(su / n - 0.5) < 5 * std::sqrt(1.0 / 12 / n));
  CHECK(std::abs(sn / n) < 5 / std::sqrt(double(n)));
  CHECK(std::abs(sn2 / n - 1) < 5 * std::sqrt(2.0 / n));
  CHECK(std::abs(sn4 / n - 3) < 5 * std::sqrt(96.0 / n));
}
