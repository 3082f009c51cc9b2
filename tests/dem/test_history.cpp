// The generic per-contact history (dem/history.hpp): the layout built from the terms that can act,
// the record operations, records carried across a neighbour rebuild and a state file by slot name,
// and the refusal of a slot no term declares.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "dem/checkpoint.hpp"
#include "dem/hash.hpp"
#include "dem/history.hpp"
#include "dem/terms/registry.hpp"
#include "dem/terms/tangential_mindlin.hpp"
#include "fixtures.hpp"

using namespace dem;

namespace {

InteractionParams sticky_rolling() {
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = RollingModel::ElasticPlastic;
  p.surface_energy = 0.05;
  return p;
}

// Two spheres pressed together and sliding past each other (gravity off), one material.
void sliding_pair(Simulation& s, const InteractionParams& p) {
  int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, p);
  const double r = 0.5e-3;
  s.particles.add(7, r, 2500, a, Vec3(-(r - 2e-6), 0, 0), Vec3(0, 0.01, 0), Vec3(0, 0, 3));
  s.particles.add(3, r, 2500, a, Vec3(r - 2e-6, 0, 0), Vec3(0, -0.01, 0.002), Vec3(1, 0, 0));
  s.params.gravity.setZero();
  s.params.dt = 1e-7;
  s.params.skin = 0.05e-3;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Rewrites a state file's payload (the header's length and the checksum follow it).
void write_state(const std::string& path, std::uint32_t version, const std::string& payload) {
  std::string out("TRENCHST", 8);
  out.append(reinterpret_cast<const char*>(&version), 4);
  const std::uint64_t len = payload.size();
  out.append(reinterpret_cast<const char*>(&len), 8);
  out += payload;
  const std::uint64_t sum = fnv1a(payload, 1469598103934665603ULL);
  out.append(reinterpret_cast<const char*>(&sum), 8);
  std::ofstream(path, std::ios::binary) << out;
}

}  // namespace

TEST_CASE("history: every key is declared by exactly one term, names unique", "[dem][history]") {
  std::set<std::string> names;
  std::vector<int> count(kHistoryKeys, 0);
  for (const auto& t : terms::registry())
    for (const HistorySlotDecl& s : t.history) {
      INFO(s.name);
      CHECK(names.insert(s.name).second);
      REQUIRE(static_cast<std::size_t>(s.key) < kHistoryKeys);
      ++count[static_cast<std::size_t>(s.key)];
      const terms::TermDecl* owner = nullptr;
      CHECK(find_history_slot(s.name, &owner) == &s);
      CHECK(owner == &t);
    }
  for (std::size_t k = 0; k < kHistoryKeys; ++k) CHECK(count[k] == 1);
}

TEST_CASE("history: the layout holds the slots of the terms that can act, at fixed offsets", "[dem][history]") {
  SECTION("Hertz-Mindlin with the constant-torque rolling: the shear spring only") {
    Simulation s;
    auto p = fixtures::frictionless(0.5);
    p.static_friction = 0.5;
    p.rolling_friction = 0.1;
    p.rolling_model = RollingModel::ConstantTorque;
    const int a = fixtures::add_mat(s, "a");
    s.materials.set_interaction(a, a, p);
    for (bool warm : {true, false}) {
      const HistoryLayout L = HistoryLayout::for_laws(s.materials, warm);
      REQUIRE(L.slots().size() == 1);
      CHECK(L.slots()[0].name == "shear");
      CHECK(L.stride() == 24);
      CHECK(L.offsets().at[static_cast<int>(HistoryKey::shear)] == 0);
      CHECK(L.offsets().at[static_cast<int>(HistoryKey::roll)] == -1);
      CHECK(L.offsets().at[static_cast<int>(HistoryKey::flags)] == -1);
      CHECK(L.offsets().at[static_cast<int>(HistoryKey::jkr_s)] == -1);
    }
  }
  SECTION("elastic-plastic rolling and JKR on one pair of a table: every slot; walls without the warm start") {
    Simulation s;
    const int a = fixtures::add_mat(s, "a"), b = fixtures::add_mat(s, "b");
    s.materials.set_interaction(a, a, fixtures::frictionless(0.5));
    s.materials.set_interaction(b, b, fixtures::frictionless(0.5));
    s.materials.set_interaction(a, b, sticky_rolling());
    const HistoryLayout P = HistoryLayout::for_laws(s.materials, true);
    CHECK(P.describe() == "shear (Vec3 at 0), roll (Vec3 at 24), jkr_s (float at 48), flags (byte at 52); stride 56");
    const HistoryLayout W = HistoryLayout::for_laws(s.materials, false);
    CHECK(W.describe() == "shear (Vec3 at 0), roll (Vec3 at 24), flags (byte at 48); stride 56");
    CHECK(W.offsets().at[static_cast<int>(HistoryKey::jkr_s)] == -1);
    // the view gives a term its slot, or nothing
    std::vector<double> rec(7, 0.0);
    const ContactHistory hp{reinterpret_cast<std::byte*>(rec.data()), P.offsets()};
    const ContactHistory hw{reinterpret_cast<std::byte*>(rec.data()), W.offsets()};
    CHECK(reinterpret_cast<std::byte*>(hp.get<float>(HistoryKey::jkr_s)) == reinterpret_cast<std::byte*>(rec.data()) + 48);
    CHECK(hw.get<float>(HistoryKey::jkr_s) == nullptr);
    CHECK(reinterpret_cast<std::byte*>(hw.get<unsigned char>(HistoryKey::flags)) ==
          reinterpret_cast<std::byte*>(rec.data()) + 48);
  }
}

TEST_CASE("history: records are copied, flipped, zeroed and tested for content without naming a slot",
          "[dem][history]") {
  Simulation s;
  const int a = fixtures::add_mat(s, "a");
  s.materials.set_interaction(a, a, sticky_rolling());
  const HistoryLayout L = HistoryLayout::for_laws(s.materials, true);
  HistoryStore st(L);
  st.assign(2);
  CHECK(L.empty(st[0]));
  const Vec3 shear(1e-6, -2e-6, 0), roll(0, 3e-9, 0);
  const float js = 0.25f;
  const unsigned char fl = 1;
  std::memcpy(st[0] + L.find("shear")->offset, static_cast<const void*>(&shear), 24);
  std::memcpy(st[0] + L.find("roll")->offset, static_cast<const void*>(&roll), 24);
  std::memcpy(st[0] + L.find("jkr_s")->offset, &js, 4);
  std::memcpy(st[0] + L.find("flags")->offset, &fl, 1);
  CHECK_FALSE(L.empty(st[0]));
  L.copy(st[0], st[1], true);   // the pair's order flipped: the springs change sign
  CHECK(st.value<Vec3>(1, "shear") == -shear);
  CHECK(st.value<Vec3>(1, "roll") == -roll);
  CHECK(st.value<float>(1, "jkr_s") == js);
  CHECK(st.value<unsigned char>(1, "flags") == fl);
  L.zero(st[1]);
  CHECK(L.empty(st[1]));
  // a flag alone is content
  std::memcpy(st[1] + L.find("flags")->offset, &fl, 1);
  CHECK_FALSE(L.empty(st[1]));

  // by name into a smaller layout (the slots its terms lack are dropped) and back (zero)
  const HistoryLayout small = HistoryLayout::of({&terms::kTangentialMindlinHistory[0]});
  HistoryStore sm(small);
  sm.assign(1);
  HistoryMap(L, small).copy(st[0], sm[0], false);
  CHECK(sm.value<Vec3>(0, "shear") == shear);
  HistoryStore back(L);
  back.assign(1);
  HistoryMap(small, L).copy(sm[0], back[0], true);
  CHECK(back.value<Vec3>(0, "shear") == -shear);
  CHECK(back.value<Vec3>(0, "roll") == Vec3::Zero());
  CHECK(back.value<unsigned char>(0, "flags") == 0);

  // a slot no term declares, or of another type than declared, is refused by name
  const HistoryLayout foreign = HistoryLayout::described({{"sheer", HistoryType::Vec3, 0, nullptr, nullptr}}, 24);
  CHECK_THROWS_WITH(HistoryMap(foreign, L), Catch::Contains("'sheer'") && Catch::Contains("declared by no term"));
  const HistoryLayout retyped = HistoryLayout::described({{"flags", HistoryType::Float, 0, nullptr, nullptr}}, 8);
  CHECK_THROWS_WITH(HistoryMap(retyped, L), Catch::Contains("'flags'") && Catch::Contains("cohesion:jkr"));
  CHECK_THROWS_WITH(HistoryLayout::described({{"shear", HistoryType::Vec3, 8, nullptr, nullptr}}, 24),
                    Catch::Contains("'shear'"));
}

TEST_CASE("history: a record follows its pair across a rebuild that flips the pair's order", "[dem][history]") {
  Simulation a, b;
  sliding_pair(a, sticky_rolling());
  sliding_pair(b, sticky_rolling());
  a.initialize();
  b.initialize();
  a.run(200);
  b.run(200);
  REQUIRE(a.contact_count() == 1);
  // the pair's first particle (lower index) becomes its second
  a.particles.permute({1, 0});
  a.invalidate_lists();
  const long long r0 = a.rebuilds;
  a.step();
  b.step();
  REQUIRE(a.rebuilds == r0 + 1);
  const auto sa = a.save_contacts(), sb = b.save_contacts();
  REQUIRE(sa.size() == 1);
  REQUIRE(sb.size() == 1);
  CHECK(sa.ids[0].a == 3);
  CHECK(sa.ids[0].b == 7);
  for (const char* v : {"shear", "roll"}) {
    INFO(v);
    const Vec3 x = sa.records.value<Vec3>(0, v), y = sb.records.value<Vec3>(0, v);
    CHECK(y.norm() > 0);
    CHECK((x - y).norm() <= 1e-9 * y.norm());
  }
  CHECK(sa.records.value<unsigned char>(0, "flags") == 1);
  CHECK(sa.records.value<float>(0, "jkr_s") == Approx(sb.records.value<float>(0, "jkr_s")).epsilon(1e-6));
}

TEST_CASE("history: a state file carries the records by slot name into another case's layout", "[dem][history]") {
  const std::string path = (std::filesystem::temp_directory_path() / "trench_history_test.bin").string();
  Simulation a;
  sliding_pair(a, sticky_rolling());
  a.initialize();
  a.run(200);
  write_checkpoint(path, "test", a);
  const auto saved = a.save_contacts();
  REQUIRE(saved.size() == 1);

  SECTION("read into a case without the elastic-plastic rolling: roll dropped, the rest placed") {
    auto p = sticky_rolling();
    p.rolling_model = RollingModel::ConstantTorque;
    Simulation c;
    sliding_pair(c, p);
    read_checkpoint(path, "test", c);
    const auto got = c.save_contacts();
    REQUIRE(got.size() == 1);
    CHECK(got.records.layout().find("roll") == nullptr);
    CHECK(got.records.value<Vec3>(0, "shear") == saved.records.value<Vec3>(0, "shear"));
    CHECK(got.records.value<float>(0, "jkr_s") == saved.records.value<float>(0, "jkr_s"));
    CHECK(got.records.value<unsigned char>(0, "flags") == 1);
  }
  SECTION("a slot the file lacks starts at zero") {
    Simulation h;
    auto p = fixtures::frictionless(0.5);
    p.static_friction = 0.5;
    sliding_pair(h, p);
    h.particles.x[0].x() += 1e-6;   // pressed harder: touching without adhesion
    h.particles.x[1].x() -= 1e-6;
    h.initialize();
    h.run(100);
    write_checkpoint(path, "test", h);
    const auto hs = h.save_contacts();
    REQUIRE(hs.size() == 1);
    Simulation c;
    sliding_pair(c, sticky_rolling());
    read_checkpoint(path, "test", c);
    const auto got = c.save_contacts();
    REQUIRE(got.size() == 1);
    CHECK(got.records.value<Vec3>(0, "shear") == hs.records.value<Vec3>(0, "shear"));
    CHECK(got.records.value<Vec3>(0, "roll") == Vec3::Zero());
    CHECK(got.records.value<unsigned char>(0, "flags") == 0);
  }
  SECTION("a slot no term declares is refused, naming it") {
    std::string all = slurp(path);
    const std::size_t at = all.find("shear");
    REQUIRE(at != std::string::npos);
    all.replace(at, 5, "sheer");
    write_state(path, 4, all.substr(20, all.size() - 28));
    Simulation c;
    sliding_pair(c, sticky_rolling());
    CHECK_THROWS_WITH(read_checkpoint(path, "test", c),
                      Catch::Contains(path) && Catch::Contains("'sheer'") && Catch::Contains("declared by no term"));
  }
  std::filesystem::remove(path);
}

TEST_CASE("history: a version-3 state file's fixed fields become the named slots", "[dem][history][checkpoint]") {
  const std::string path = (std::filesystem::temp_directory_path() / "trench_history_v3.bin").string();
  Simulation a;
  sliding_pair(a, sticky_rolling());
  a.initialize();
  a.run(200);
  const Simulation::State st = a.capture();
  REQUIRE(st.contacts.size() == 1);
  // the version-3 payload, written field by field as that version did
  std::string w;
  auto pod = [&](const auto& v) { w.append(reinterpret_cast<const char*>(&v), sizeof v); };
  auto str = [&](const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    w += s;
  };
  auto vec = [&](const auto& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) w.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  };
  str("test");
  pod(std::uint32_t{1});
  str("a");
  pod(st.time);
  pod(st.step_count);
  pod(st.rebuilds);
  const ParticleStore& p = st.particles;
  vec(p.id); vec(p.radius); vec(p.mass); vec(p.inertia); vec(p.material); vec(p.layer);
  vec(p.x); vec(p.v); vec(p.w); vec(p.f); vec(p.t);
  vec(st.x_build);
  vec(st.wall_point); vec(st.wall_base); vec(st.wall_shift);
  struct V3 {
    Id a, b;
    Vec3 shear, roll;
    unsigned char flags;
    float jkr_s;
  };
  const SavedContacts& c = st.contacts;
  std::vector<V3> old = {{c.ids[0].a, c.ids[0].b, c.records.value<Vec3>(0, "shear"), c.records.value<Vec3>(0, "roll"),
                          c.records.value<unsigned char>(0, "flags"), c.records.value<float>(0, "jkr_s")}};
  vec(old);
  for (int k = 0; k < 3; ++k) pod(std::uint8_t{0});
  for (int k = 0; k < 6; ++k) pod(0.0);
  str("");
  pod(a.skin());
  pod(a.adhesion_margin());
  write_state(path, 3, w);

  Simulation b;
  sliding_pair(b, sticky_rolling());
  read_checkpoint(path, "test", b);
  const auto got = b.save_contacts();
  REQUIRE(got.size() == 1);
  for (const char* v : {"shear", "roll"}) CHECK(got.records.value<Vec3>(0, v) == c.records.value<Vec3>(0, v));
  CHECK(got.records.value<float>(0, "jkr_s") == c.records.value<float>(0, "jkr_s"));
  CHECK(got.records.value<unsigned char>(0, "flags") == 1);
  // and it continues as the run that wrote it
  a.run(100);
  b.run(100);
  CHECK(fixtures::hash_state(a) == fixtures::hash_state(b));
  std::filesystem::remove(path);
}
