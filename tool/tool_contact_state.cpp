// ToolContact's checkpoint bytes (serialize_state / restore_state): the candidate lists with
// their build's pose, reach and largest radius, the carried contacts with their history records
// (the records' layout by slot name, dem/history.hpp; the fixed shear, roll and flags of the
// first format are still read), the last load and the build counters.
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "tool/tool_contact.hpp"

namespace tool {

namespace {

struct Out {
  std::string b;
  template <class T>
  void pod(const T& v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void vec(const Vec3& v) {
    for (int k = 0; k < 3; ++k) pod(v[k]);
  }
  void load(const ToolLoad& L) {
    for (const Vec3* v : {&L.force, &L.moment, &L.normal_elastic, &L.normal_damping, &L.tangential}) vec(*v);
    for (std::size_t n : {L.contacts, L.particles_touching, L.particles_near, L.tunnelled}) pod<std::uint64_t>(n);
  }
};
struct In {
  const std::string& b;
  std::size_t pos = 0;
  template <class T>
  T pod() {
    if (pos + sizeof(T) > b.size()) throw std::runtime_error("tool contact state: truncated");
    T v;
    std::memcpy(&v, b.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  Vec3 vec() {
    Vec3 v;
    for (int k = 0; k < 3; ++k) {
      v[k] = pod<double>();
      if (!std::isfinite(v[k])) throw std::runtime_error("tool contact state: a non-finite value");
    }
    return v;
  }
  void raw(std::byte* to, std::size_t n) {
    if (n > b.size() - pos) throw std::runtime_error("tool contact state: truncated");
    if (n) std::memcpy(to, b.data() + pos, n);
    pos += n;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > b.size() - pos) throw std::runtime_error("tool contact state: truncated");
    std::string s = b.substr(pos, n);
    pos += n;
    return s;
  }
  std::size_t count(std::size_t per_item) {
    const auto n = pod<std::uint64_t>();
    if (per_item == 0 || n > (b.size() - pos) / per_item) throw std::runtime_error("tool contact state: corrupt length");
    return static_cast<std::size_t>(n);
  }
  ToolLoad load() {
    ToolLoad L;
    for (Vec3* v : {&L.force, &L.moment, &L.normal_elastic, &L.normal_damping, &L.tangential}) *v = vec();
    for (std::size_t* n : {&L.contacts, &L.particles_touching, &L.particles_near, &L.tunnelled})
      *n = static_cast<std::size_t>(pod<std::uint64_t>());
    return L;
  }
};
constexpr std::uint64_t kToolStateMagic1 = 0x3154434154434f54ULL;   // "TOTCATC1": shear, roll, flags fixed
constexpr std::uint64_t kToolStateMagic = 0x3254434154434f54ULL;    // "TOTCATC2": records by slot name

// A state's records: every real value finite, and the slots known to this build.
void check_records(const dem::HistoryStore& r) {
  try {
    (void)dem::HistoryMap(r.layout(), r.layout());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("tool contact state: ") + e.what());
  }
  for (const auto& s : r.layout().slots())
    for (std::size_t k = 0; k < r.size(); ++k) {
      double d[3] = {0, 0, 0};
      if (s.type == dem::HistoryType::Vec3) std::memcpy(d, r[k] + s.offset, sizeof d);
      if (s.type == dem::HistoryType::Float) {
        float f;
        std::memcpy(&f, r[k] + s.offset, sizeof f);
        d[0] = f;
      }
      for (double x : d)
        if (!std::isfinite(x)) throw std::runtime_error("tool contact state: a non-finite value");
    }
}
}  // namespace

std::string ToolContact::serialize_state() const {
  Out o;
  o.pod(kToolStateMagic);
  o.pod<std::uint8_t>(built_ ? 1 : 0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) o.pod(pose_build_.matrix()(r, c));
  o.pod(reach_build_);
  o.pod(rmax_build_);
  o.pod<std::uint64_t>(entries_.size());
  for (const Entry& e : entries_) {
    o.pod<std::int64_t>(e.i);
    o.pod<std::int64_t>(e.id);
    for (std::uint32_t v : {e.cand_begin, e.cand_end, e.hist_begin, e.hist_end}) o.pod(v);
  }
  o.pod<std::uint64_t>(cand_.size());
  for (int c : cand_) o.pod<std::int32_t>(c);
  // the records' layout by slot name, then per contact its feature, hand-over point and record
  const dem::HistoryLayout& hl = hist_rec_.layout();
  o.pod<std::uint32_t>(static_cast<std::uint32_t>(hl.slots().size()));
  for (const auto& sl : hl.slots()) {
    o.pod<std::uint64_t>(sl.name.size());
    o.b.append(sl.name);
    o.pod<std::uint8_t>(static_cast<std::uint8_t>(sl.type));
    o.pod<std::uint32_t>(sl.offset);
  }
  o.pod<std::uint32_t>(static_cast<std::uint32_t>(hl.stride()));
  o.pod<std::uint64_t>(hist_.size());
  for (std::size_t k = 0; k < hist_.size(); ++k) {
    const Hist& h = hist_[k];
    o.pod<std::uint8_t>(static_cast<std::uint8_t>(h.key.type));
    o.pod<std::int32_t>(h.key.a);
    o.pod<std::int32_t>(h.key.b);
    o.vec(h.point);
    o.b.append(reinterpret_cast<const char*>(hist_rec_[k]), hl.stride());
  }
  o.load(load_);
  o.pod<std::uint64_t>(layers_.size());
  for (const LayerLoad& l : layers_) {
    o.pod<std::int32_t>(l.layer);
    o.vec(l.force);
    o.vec(l.moment);
    o.pod<std::uint64_t>(l.contacts);
  }
  o.pod(builds_);
  o.pod(motion_builds_);
  return o.b;
}

void ToolContact::restore_state(const std::string& s) {
  In in{s};
  const auto magic = in.pod<std::uint64_t>();
  if (magic != kToolStateMagic && magic != kToolStateMagic1)
    throw std::runtime_error("tool contact state: not a tool contact state");
  const bool built = in.pod<std::uint8_t>() != 0;
  Pose pb = Pose::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pb.matrix()(r, c) = in.pod<double>();
  if (!pb.matrix().allFinite()) throw std::runtime_error("tool contact state: a non-finite build pose");
  const double reach = in.pod<double>(), rmax = in.pod<double>();
  std::vector<Entry> entries(in.count(32));
  for (Entry& e : entries) {
    e.i = static_cast<dem::Index>(in.pod<std::int64_t>());
    e.id = static_cast<dem::Id>(in.pod<std::int64_t>());
    e.cand_begin = in.pod<std::uint32_t>();
    e.cand_end = in.pod<std::uint32_t>();
    e.hist_begin = in.pod<std::uint32_t>();
    e.hist_end = in.pod<std::uint32_t>();
  }
  std::vector<int> cand(in.count(4));
  const int ntri = static_cast<int>(finder_.mesh().size());
  for (int& c : cand) {
    c = in.pod<std::int32_t>();
    if (c < 0 || c >= ntri) throw std::runtime_error("tool contact state: a candidate triangle not in the mesh");
  }
  // the records' layout: by slot name (TOTCATC2), or the fixed shear, roll and flags of TOTCATC1
  std::vector<dem::HistoryLayout::Slot> slots;
  std::size_t stride = 56;
  if (magic == kToolStateMagic1) {
    slots = {{"shear", dem::HistoryType::Vec3, 0, nullptr, nullptr},
             {"roll", dem::HistoryType::Vec3, 24, nullptr, nullptr},
             {"flags", dem::HistoryType::Byte, 48, nullptr, nullptr}};
  } else {
    const auto ns = in.pod<std::uint32_t>();
    if (ns > 64) throw std::runtime_error("tool contact state: corrupt history layout");
    for (std::uint32_t k = 0; k < ns; ++k) {
      dem::HistoryLayout::Slot sl{in.str(), dem::HistoryType::Byte, 0, nullptr, nullptr};
      sl.type = static_cast<dem::HistoryType>(in.pod<std::uint8_t>());
      sl.offset = in.pod<std::uint32_t>();
      slots.push_back(std::move(sl));
    }
    stride = in.pod<std::uint32_t>();
    if (stride > 4096) throw std::runtime_error("tool contact state: corrupt history layout");
  }
  dem::HistoryStore rec;
  try {
    rec = dem::HistoryStore(dem::HistoryLayout::described(slots, stride));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("tool contact state: corrupt history layout: ") + e.what());
  }
  std::vector<Hist> hist(in.count(magic == kToolStateMagic1 ? 9 + 72 + 1 : 9 + 24 + stride));
  rec.assign(hist.size());
  for (std::size_t k = 0; k < hist.size(); ++k) {
    Hist& h = hist[k];
    const auto t = in.pod<std::uint8_t>();
    if (t > static_cast<std::uint8_t>(FeatureType::Vertex)) throw std::runtime_error("tool contact state: bad feature type");
    h.key.type = static_cast<FeatureType>(t);
    h.key.a = in.pod<std::int32_t>();
    h.key.b = in.pod<std::int32_t>();
    if (magic == kToolStateMagic1) {
      const Vec3 shear = in.vec(), roll = in.vec();
      h.point = in.vec();
      const auto flags = in.pod<unsigned char>();
      std::memcpy(rec[k], static_cast<const void*>(&shear), sizeof shear);
      std::memcpy(rec[k] + 24, static_cast<const void*>(&roll), sizeof roll);
      std::memcpy(rec[k] + 48, &flags, 1);
    } else {
      h.point = in.vec();
      in.raw(rec[k], stride);
    }
  }
  check_records(rec);
  for (const Entry& e : entries)
    if (e.cand_begin > e.cand_end || e.cand_end > cand.size() || e.hist_begin > e.hist_end || e.hist_end > hist.size() ||
        e.i < 0)
      throw std::runtime_error("tool contact state: an entry's ranges are out of bounds");
  const ToolLoad load = in.load();
  std::vector<LayerLoad> layers(in.count(4 + 48 + 8));
  for (LayerLoad& l : layers) {
    l.layer = in.pod<std::int32_t>();
    l.force = in.vec();
    l.moment = in.vec();
    l.contacts = static_cast<std::size_t>(in.pod<std::uint64_t>());
  }
  const auto builds = in.pod<long long>(), motion_builds = in.pod<long long>();
  if (in.pos != s.size()) throw std::runtime_error("tool contact state: trailing bytes");
  built_ = built;
  pose_build_ = pb;
  reach_build_ = reach;
  rmax_build_ = rmax;
  entries_ = std::move(entries);
  cand_ = std::move(cand);
  hist_ = std::move(hist);
  hist_rec_ = std::move(rec);   // moved into the simulation's layout by name at the next compute
  load_ = load;
  layers_ = std::move(layers);
  builds_ = builds;
  motion_builds_ = motion_builds;
}

}  // namespace tool
