#include "dem/checkpoint.hpp"
#include "dem/hash.hpp"

#include <cerrno>
#include <cmath>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace dem {

namespace {
constexpr char kMagic[8] = {'T', 'R', 'E', 'N', 'C', 'H', 'S', 'T'};

// The checksum of the state files: FNV-1a with the basis these files have always used
// (1469598103934665603, one digit short of the published one); kept so that saved states load.
constexpr std::uint64_t kChecksumBasis = 1469598103934665603ULL;
std::uint64_t checksum(std::string_view s) { return fnv1a(s, kChecksumBasis); }

struct Writer {
  std::string buf;
  template <class T>
  void pod(const T& v) { buf.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf.append(s);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

struct Reader {
  std::string_view buf;
  std::size_t pos = 0;
  std::string path;
  void need(std::size_t n) {
    // n may be any 64-bit length read from the file: compare without forming pos + n
    if (n > buf.size() - pos) throw CheckpointError(path + ": truncated state file");
  }
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string str() {
    auto n = pod<std::uint64_t>();
    need(n);
    std::string s(buf.substr(pos, n));
    pos += n;
    return s;
  }
  template <class T>
  std::vector<T> vec() {
    auto n = pod<std::uint64_t>();
    if (n > buf.size()) throw CheckpointError(path + ": corrupt array length");
    need(n * sizeof(T));
    std::vector<T> v(n);
    // the element types are plain data laid out as written (Eigen vectors of doubles included)
    if (n) std::memcpy(static_cast<void*>(v.data()), buf.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
    return v;
  }
};
// The numbers a run can have written: a state file that passes the checksum but holds others (a
// file written by another program, or corrupted before the checksum was taken) is refused here,
// before the restore builds a neighbour grid from it. Positions beyond kMaxCoordinate cannot come
// from a run, nor can radii beyond it (the grid's extent and cell size must stay finite). Found by
// tests/fuzz/fuzz_checkpoint.cpp: a NaN in the positions of the last neighbour build (x_build)
// reached the grid's cell coordinates (a float-to-int conversion of NaN, undefined behaviour).
constexpr double kMaxCoordinate = 1e12;   // m
void check_state(const Simulation::State& s, const std::string& path) {
  auto bad = [&](const std::string& what) { throw CheckpointError(path + ": " + what + " (file corrupt)"); };
  if (!std::isfinite(s.time) || s.time < 0) bad("time not a finite number >= 0");
  if (s.step_count < 0 || s.rebuilds < 0) bad("negative step or rebuild count");
  const ParticleStore& p = s.particles;
  auto finite = [](const std::vector<Vec3>& v) {
    for (const Vec3& x : v)
      if (!x.allFinite()) return false;
    return true;
  };
  auto bounded = [](const std::vector<Vec3>& v) {
    for (const Vec3& x : v)
      if (!x.allFinite() || !(x.cwiseAbs().maxCoeff() <= kMaxCoordinate)) return false;   // maxCoeff skips NaN
    return true;
  };
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(p.radius[i] > 0 && p.radius[i] <= kMaxCoordinate && std::isfinite(p.mass[i]) && p.mass[i] > 0 &&
          std::isfinite(p.inertia[i]) && p.inertia[i] > 0))
      bad("particle " + std::to_string(i) + " with a radius (0, 1e12] m, mass or inertia that is not a finite number > 0");
  if (!bounded(p.x) || !bounded(s.x_build))
    bad("particle position not finite or beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) + " m");
  if (!finite(p.v) || !finite(p.w) || !finite(p.f) || !finite(p.t)) bad("particle velocity, force or torque not finite");
  if (!bounded(s.wall_point) || !bounded(s.wall_base) || !bounded(s.wall_shift))
    bad("wall position not finite or beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) + " m");
}

// Version 4 contacts: the records' layout by slot name (name, type, offset; the stride), the ids,
// then the records as they lie in memory. A reader places them by name (HistoryMap).
void write_contacts(Writer& w, const SavedContacts& c) {
  const HistoryLayout& L = c.records.layout();
  w.pod<std::uint32_t>(static_cast<std::uint32_t>(L.slots().size()));
  for (const HistoryLayout::Slot& s : L.slots()) {
    w.str(s.name);
    w.pod<std::uint8_t>(static_cast<std::uint8_t>(s.type));
    w.pod<std::uint32_t>(s.offset);
  }
  w.pod<std::uint32_t>(static_cast<std::uint32_t>(L.stride()));
  w.vec(c.ids);
  const std::uint64_t bytes = c.records.size() * L.stride();
  w.pod(bytes);
  if (bytes) w.buf.append(reinterpret_cast<const char*>(c.records.data()), bytes);
}

SavedContacts read_contacts(Reader& r) {
  const std::string& path = r.path;
  const auto ns = r.pod<std::uint32_t>();
  if (ns > 64) throw CheckpointError(path + ": corrupt contact history layout (" + std::to_string(ns) + " slots)");
  std::vector<HistoryLayout::Slot> slots;
  for (std::uint32_t k = 0; k < ns; ++k) {
    HistoryLayout::Slot s;
    s.name = r.str();
    s.type = static_cast<HistoryType>(r.pod<std::uint8_t>());
    s.offset = r.pod<std::uint32_t>();
    s.decl = nullptr;
    s.term = nullptr;
    slots.push_back(std::move(s));
  }
  const auto stride = r.pod<std::uint32_t>();
  if (stride > 4096) throw CheckpointError(path + ": corrupt contact history layout (stride " + std::to_string(stride) + ")");
  SavedContacts c;
  try {
    c.records = HistoryStore(HistoryLayout::described(slots, stride));
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": corrupt contact history layout: " + e.what());
  }
  c.ids = r.vec<SavedContacts::Ids>();
  const auto bytes = r.pod<std::uint64_t>();
  if (bytes != c.ids.size() * static_cast<std::uint64_t>(stride))
    throw CheckpointError(path + ": corrupt contact history (" + std::to_string(bytes) + " bytes for " +
                          std::to_string(c.ids.size()) + " records of " + std::to_string(stride) + ")");
  r.need(bytes);
  c.records.assign(c.ids.size());
  if (bytes) std::memcpy(c.records.data(), r.buf.data() + r.pos, bytes);
  r.pos += bytes;
  return c;
}

// Versions 1 to 3 saved fixed fields per contact; they become the slots of those names.
template <class Legacy>
SavedContacts legacy_contacts(Reader& r, bool has_jkr_s) {
  std::vector<HistoryLayout::Slot> slots = {{"shear", HistoryType::Vec3, 0, nullptr, nullptr},
                                            {"roll", HistoryType::Vec3, 24, nullptr, nullptr},
                                            {"flags", HistoryType::Byte, 48, nullptr, nullptr}};
  if (has_jkr_s) slots.push_back({"jkr_s", HistoryType::Float, 52, nullptr, nullptr});
  SavedContacts c;
  c.records = HistoryStore(HistoryLayout::described(slots, 56));
  for (const Legacy& l : r.vec<Legacy>()) {
    c.ids.push_back({l.a, l.b});
    std::byte* rec = c.records.append();
    std::memcpy(rec, static_cast<const void*>(&l.shear), sizeof(Vec3));
    std::memcpy(rec + 24, static_cast<const void*>(&l.roll), sizeof(Vec3));
    std::memcpy(rec + 48, &l.flags, 1);
    if constexpr (requires { l.jkr_s; }) std::memcpy(rec + 52, &l.jkr_s, sizeof(float));
  }
  return c;
}
struct ContactV1 {   // version 1: no JKR warm start (the first step of each contact solves in closed form)
  Id a, b;
  Vec3 shear, roll;
  unsigned char flags;
};
struct ContactV2 {   // versions 2 and 3
  Id a, b;
  Vec3 shear, roll;
  unsigned char flags;
  float jkr_s;
};

// Every real value finite, and >= 0 where its slot is declared so.
void check_history(const SavedContacts& c, const std::string& path) {
  for (const HistoryLayout::Slot& s : c.records.layout().slots()) {
    const bool nonneg = s.decl && s.decl->nonnegative;
    for (std::size_t k = 0; k < c.records.size(); ++k) {
      const std::byte* p = c.records[k] + s.offset;
      bool ok = true;
      if (s.type == HistoryType::Vec3) {
        double d[3];
        std::memcpy(d, p, sizeof d);
        for (double x : d) ok = ok && std::isfinite(x) && (!nonneg || x >= 0);
      } else if (s.type == HistoryType::Float) {
        float f;
        std::memcpy(&f, p, sizeof f);
        ok = std::isfinite(f) && (!nonneg || f >= 0);
      }
      if (!ok) throw CheckpointError(path + ": contact history with a non-finite or negative value (slot '" + s.name + "')");
    }
  }
}

}  // namespace

void write_checkpoint(const std::string& path, const std::string& kind, const Simulation& sim,
                      const std::string& extra) {
  const Simulation::State s = sim.capture();
  Writer w;
  w.str(kind);
  w.pod<std::uint32_t>(sim.materials.size());
  for (int i = 0; i < sim.materials.size(); ++i) w.str(sim.materials.material(i).name);
  w.pod(s.time);
  w.pod(s.step_count);
  w.pod(s.rebuilds);
  const ParticleStore& p = s.particles;
  w.vec(p.id); w.vec(p.radius); w.vec(p.mass); w.vec(p.inertia); w.vec(p.material); w.vec(p.layer);
  w.vec(p.x); w.vec(p.v); w.vec(p.w); w.vec(p.f); w.vec(p.t);
  w.vec(s.x_build);
  w.vec(s.wall_point); w.vec(s.wall_base); w.vec(s.wall_shift);
  write_contacts(w, s.contacts);   // version 4: by slot name
  {   // version 3: the periodic box (axes as 0/1 bytes, then lo and hi)
    const PeriodicBox& B = sim.params.periodic;
    for (int k = 0; k < 3; ++k) w.pod<std::uint8_t>(B.axis[k] ? 1 : 0);
    for (int k = 0; k < 3; ++k) w.pod(B.lo[k]);
    for (int k = 0; k < 3; ++k) w.pod(B.hi[k]);
  }
  w.str(extra);
  // version 3 section: list margins in use
  w.pod(sim.skin());
  w.pod(sim.adhesion_margin());
  std::string head(kMagic, 8);
  Writer h;
  h.pod<std::uint32_t>(kCheckpointVersion);
  h.pod<std::uint64_t>(w.buf.size());
  const std::uint64_t sum = checksum(w.buf);
  const std::string tmp = path + ".tmp";
  {
    // the previous state file under `path` stays until the new one is complete; every failure
    // (a full disk shows at the close) is reported with the system's reason
    errno = 0;
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw CheckpointError(path + ": cannot write state file: " + std::strerror(errno ? errno : EIO));
    f.write(head.data(), head.size());
    f.write(h.buf.data(), h.buf.size());
    f.write(w.buf.data(), w.buf.size());
    f.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    f.close();
    if (!f) {
      const int e = errno ? errno : EIO;
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw CheckpointError(path + ": write failed: " + std::strerror(e) +
                            (e == ENOSPC ? " (the disk is full; an earlier state file there is untouched)" : ""));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw CheckpointError(path + ": cannot rename " + tmp + " into place: " + ec.message());
}

std::string read_checkpoint(const std::string& path, const std::string& kind, Simulation& sim) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw CheckpointError(path + ": cannot open state file");
  std::string all(static_cast<std::size_t>(f.tellg()), '\0');
  f.seekg(0);
  f.read(all.data(), static_cast<std::streamsize>(all.size()));
  if (!f) throw CheckpointError(path + ": cannot read state file");
  if (all.size() < 8 + 4 + 8 + 8 || std::memcmp(all.data(), kMagic, 8) != 0)
    throw CheckpointError(path + ": not a trench-simulation state file (bad magic)");
  std::uint32_t ver;
  std::uint64_t len;
  std::memcpy(&ver, all.data() + 8, 4);
  std::memcpy(&len, all.data() + 12, 8);
  if (ver < 1 || ver > kCheckpointVersion)
    throw CheckpointError(path + ": state file format version " + std::to_string(ver) + ", this build reads versions 1 to " +
                          std::to_string(kCheckpointVersion));
  if (all.size() != 20 + len + 8) throw CheckpointError(path + ": truncated or padded state file");
  const std::string_view payload = std::string_view(all).substr(20, len);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + 20 + len, 8);
  if (sum != checksum(payload)) throw CheckpointError(path + ": checksum mismatch (file corrupt)");
  Reader r{payload, 0, path};
  const std::string k = r.str();
  if (k != kind) throw CheckpointError(path + ": holds a '" + k + "' state, expected '" + kind + "'");
  const auto nm = r.pod<std::uint32_t>();
  if (static_cast<int>(nm) != sim.materials.size())
    throw CheckpointError(path + ": state has " + std::to_string(nm) + " materials, the case " +
                          std::to_string(sim.materials.size()));
  for (std::uint32_t i = 0; i < nm; ++i) {
    std::string name = r.str();
    if (name != sim.materials.material(i).name)
      throw CheckpointError(path + ": material " + std::to_string(i) + " is '" + name + "' in the state file, '" +
                            sim.materials.material(i).name + "' in the case");
  }
  Simulation::State s;
  s.time = r.pod<double>();
  s.step_count = r.pod<long long>();
  s.rebuilds = r.pod<long long>();
  ParticleStore& p = s.particles;
  p.id = r.vec<Id>(); p.radius = r.vec<double>(); p.mass = r.vec<double>(); p.inertia = r.vec<double>();
  p.material = r.vec<int>(); p.layer = r.vec<int>();
  p.x = r.vec<Vec3>(); p.v = r.vec<Vec3>(); p.w = r.vec<Vec3>(); p.f = r.vec<Vec3>(); p.t = r.vec<Vec3>();
  const std::size_t n = p.id.size();
  for (auto sz : {p.radius.size(), p.mass.size(), p.inertia.size(), p.material.size(), p.layer.size(), p.x.size(),
                  p.v.size(), p.w.size(), p.f.size(), p.t.size()})
    if (sz != n) throw CheckpointError(path + ": inconsistent particle arrays");
  s.x_build = r.vec<Vec3>();
  s.wall_point = r.vec<Vec3>();
  s.wall_base = r.vec<Vec3>();
  s.wall_shift = r.vec<Vec3>();
  if (ver == 1) s.contacts = legacy_contacts<ContactV1>(r, false);
  else if (ver <= 3) s.contacts = legacy_contacts<ContactV2>(r, true);
  else s.contacts = read_contacts(r);
  check_history(s.contacts, path);
  PeriodicBox box;   // versions 1 and 2: no periodic axes
  if (ver >= 3) {
    for (int k = 0; k < 3; ++k) {
      const auto b = r.pod<std::uint8_t>();
      if (b > 1) throw CheckpointError(path + ": corrupt periodic box");
      box.axis[k] = b == 1;
    }
    for (int k = 0; k < 3; ++k) box.lo[k] = r.pod<double>();
    for (int k = 0; k < 3; ++k) box.hi[k] = r.pod<double>();
  }
  const PeriodicBox& want = sim.params.periodic;
  bool same = box.axis == want.axis;
  for (int k = 0; k < 3 && same; ++k)
    if (want.axis[k]) same = box.lo[k] == want.lo[k] && box.hi[k] == want.hi[k];
  if (!same)
    throw CheckpointError(path + ": the state's periodic box (axes '" + box.axes_text() +
                          "') differs from the case's (axes '" + want.axes_text() + "' and their bounds)");
  std::string extra = r.str();
  if (ver >= 3) {
    s.skin = r.pod<double>();
    s.adhesion_margin = r.pod<double>();
    if (!(std::isfinite(s.skin) && s.skin > 0) || !(std::isfinite(s.adhesion_margin) && s.adhesion_margin >= 0))
      throw CheckpointError(path + ": bad skin or adhesion margin in state file");
  }
  if (r.pos != payload.size()) throw CheckpointError(path + ": trailing data in state file");
  for (int m : p.material)
    if (m < 0 || m >= static_cast<int>(nm)) throw CheckpointError(path + ": particle with unknown material");
  check_state(s, path);
  all.clear();
  all.shrink_to_fit();
  try {
    sim.restore(std::move(s));
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": " + e.what());
  }
  return extra;
}

}  // namespace dem
