#include "tool/tool_contact.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "dem/contact_law.hpp"

namespace tool {

namespace {

void add_layer(std::vector<LayerLoad>& v, int layer, const Vec3& f, const Vec3& m) {
  for (auto& l : v)
    if (l.layer == layer) {
      l.force += f;
      l.moment += m;
      ++l.contacts;
      return;
    }
  LayerLoad l;
  l.layer = layer;
  l.force = f;
  l.moment = m;
  l.contacts = 1;
  v.push_back(l);
}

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
constexpr std::uint64_t kToolStateMagic = 0x3154434154434f54ULL;   // "TOTCATC1"
}  // namespace

ToolContact::ToolContact(TriangleMesh mesh, int material) : finder_(std::move(mesh)), material_(material) {
  const TriangleMesh& m = finder_.mesh();
  if (m.size() == 0) throw std::invalid_argument("tool contact: the mesh has no triangles");
  mesh_box_.setEmpty();
  for (const Vec3& v : m.vertices) {
    mesh_box_.extend(v);
    mesh_radius_ = std::max(mesh_radius_, v.norm());
  }
}

void ToolContact::attach(dem::Simulation& sim) {
  if (attached_) throw std::invalid_argument("tool contact: already attached to a simulation");
  if (material_ < 0 || material_ >= sim.materials.size())
    throw std::invalid_argument("tool contact: tool material index " + std::to_string(material_) +
                                " is not in the material table");
  std::vector<bool> seen(sim.materials.size(), false);
  for (int m : sim.particles.material)
    if (m >= 0 && m < sim.materials.size() && !seen[m]) {
      seen[m] = true;
      if (!sim.materials.has_interaction(m, material_))
        throw std::invalid_argument("tool contact: no interaction between particle material '" +
                                    sim.materials.material(m).name + "' and tool material '" +
                                    sim.materials.material(material_).name + "'");
    }
  sim.add_force_provider([this](dem::Simulation& s) { compute(s); });
  // Re-sorts renumber particles: history is matched by particle id, and the candidate lists are
  // rebuilt from the new indices right here, so nothing refers to old indices afterwards.
  sim.add_rebuild_listener([this](dem::Simulation& s, const std::vector<dem::Index>&) { build_candidates(s); });
  attached_ = true;
}

bool ToolContact::tool_moved_beyond_half_skin(double skin) const {
  // tool-frame coordinates of a world point: q_now = D q_build with D = pose^-1 pose_build
  const Pose D = pose_.inverse() * pose_build_;
  const double angle = Eigen::AngleAxisd(D.linear()).angle();
  const double reach = mesh_radius_ + rmax_build_ + reach_build_;
  const double moved = D.translation().norm() + 2.0 * std::sin(0.5 * std::abs(angle)) * reach;
  return moved > 0.5 * skin;
}

void ToolContact::build_candidates(const dem::Simulation& sim) {
  const auto t0 = std::chrono::steady_clock::now();
  const dem::ParticleStore& P = sim.particles;
  const std::size_t n = P.size();
  double rmax = 0;
  for (double r : P.radius) rmax = std::max(rmax, r);
  const double reach = sim.adhesion_margin() + 1.5 * sim.skin();

  // old history by particle id
  std::vector<std::pair<dem::Id, std::uint32_t>> old;
  old.reserve(entries_.size());
  for (std::uint32_t k = 0; k < entries_.size(); ++k)
    if (entries_[k].hist_end > entries_[k].hist_begin) old.push_back({entries_[k].id, k});
  std::sort(old.begin(), old.end());

  std::vector<Entry> entries;
  std::vector<int> cand;
  std::vector<Hist> hist;
  std::vector<int> tmp;
  const Pose inv = pose_.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 q = inv * P.x[i];
    const double rq = P.radius[i] + reach;
    if (mesh_box_.exteriorDistance(q) > rq) continue;
    finder_.candidates(q, rq, tmp);
    if (tmp.empty()) continue;
    Entry e;
    e.i = static_cast<dem::Index>(i);
    e.id = P.id[i];
    e.cand_begin = static_cast<std::uint32_t>(cand.size());
    cand.insert(cand.end(), tmp.begin(), tmp.end());
    e.cand_end = static_cast<std::uint32_t>(cand.size());
    e.hist_begin = e.hist_end = static_cast<std::uint32_t>(hist.size());
    auto it = std::lower_bound(old.begin(), old.end(), std::pair<dem::Id, std::uint32_t>{e.id, 0});
    if (it != old.end() && it->first == e.id) {
      const Entry& o = entries_[it->second];
      hist.insert(hist.end(), hist_.begin() + o.hist_begin, hist_.begin() + o.hist_end);
      e.hist_end = static_cast<std::uint32_t>(hist.size());
    }
    entries.push_back(e);
  }
  // history of particles that left the tool's reach is dropped (their contacts have ended)
  entries_ = std::move(entries);
  cand_ = std::move(cand);
  hist_ = std::move(hist);
  pose_build_ = pose_;
  reach_build_ = reach;
  rmax_build_ = rmax;
  built_ = true;
  ++builds_;
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ToolContact::evaluate_chunk(dem::Simulation& sim, std::size_t e0, std::size_t e1, Partial& out) const {
  dem::ParticleStore& P = sim.particles;
  out.load = ToolLoad{};
  out.layers.clear();
  out.hist.clear();
  out.count.assign(e1 - e0, 0);
  const Pose inv = pose_.inverse();
  const Eigen::Matrix3d Rw = pose_.linear();
  const Vec3 xref = pose_ * ref_tool_;
  const double dt = sim.params.dt;
  const bool has_layer = P.layer.size() == P.size();

  std::vector<int> cl;
  std::vector<SurfaceContact> found;
  struct Use {
    const SurfaceContact* c;
    bool flip;
    int old;   // index into hist_ (absolute) or -1
  };
  std::vector<Use> use;
  std::vector<char> old_taken;

  for (std::size_t k = e0; k < e1; ++k) {
    const Entry& e = entries_[k];
    const dem::Index i = e.i;
    const Vec3 xi = P.x[i], vi = P.v[i], wi = P.w[i];
    const double ri = P.radius[i], mi = P.mass[i], Ii = P.inertia[i];
    const dem::ContactLaw& law = sim.materials.law(P.material[i], material_);
    const double margin = law.jkr ? sim.adhesion_margin() : 0.0;
    const Vec3 q = inv * xi;
    cl.assign(cand_.begin() + e.cand_begin, cand_.begin() + e.cand_end);
    finder_.contacts(q, ri, cl, found, margin);
    if (found.empty()) continue;

    // which contacts act (see the header: front side, or the nearest one when tunnelled)
    use.clear();
    if (found[0].back_side) {
      use.push_back({&found[0], true, -1});
      ++out.load.tunnelled;
    } else {
      for (const auto& c : found)
        if (!c.back_side) use.push_back({&c, false, -1});
    }
    // history: same feature key, else inherit from the nearest ending contact of this particle
    const std::uint32_t hb = e.hist_begin, he = e.hist_end;
    old_taken.assign(he - hb, 0);
    for (auto& u : use)
      for (std::uint32_t h = hb; h < he; ++h)
        if (!old_taken[h - hb] && hist_[h].key == u.c->feature) {
          u.old = static_cast<int>(h);
          old_taken[h - hb] = 1;
          break;
        }
    for (std::uint32_t h = hb; h < he; ++h)   // keys still present but not acting: not "ending"
      if (!old_taken[h - hb])
        for (const auto& c : found)
          if (hist_[h].key == c.feature) old_taken[h - hb] = 1;
    for (auto& u : use) {
      if (u.old >= 0) continue;
      double best = 2.0 * ri;
      int bi = -1;
      for (std::uint32_t h = hb; h < he; ++h) {
        if (old_taken[h - hb]) continue;
        const double d = (hist_[h].point - u.c->point).norm();
        if (d < best) {
          best = d;
          bi = static_cast<int>(h);
        }
      }
      if (bi >= 0) {
        u.old = bi;
        old_taken[bi - hb] = 1;
      }
    }

    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    const int layer = has_layer ? P.layer[i] : -1;
    for (const auto& u : use) {
      const SurfaceContact& c = *u.c;
      dem::ContactGeometry g;
      g.n = Rw * c.normal;
      double li = c.distance;
      g.delta = ri - c.distance;
      if (u.flip) {
        g.n = -g.n;
        li = -c.distance;
        g.delta = ri + c.distance;
      }
      g.R = ri;
      g.m = mi;
      g.li = li;
      g.lj = 0;
      const Vec3 p = xi - li * g.n;   // contact point (the surface point), world
      const Vec3 vtool = v_ref_ + omega_.cross(p - xref);
      const Vec3 vrel = vi - li * wi.cross(g.n) - vtool;
      g.vn = vrel.dot(g.n);
      g.vt = vrel - g.vn * g.n;
      g.dt = dt;
      const Vec3 wr = wi - omega_;
      g.w_roll = wr - wr.dot(g.n) * g.n;
      g.I_roll = Ii + mi * li * li;
      Hist hs;
      hs.key = c.feature;
      hs.point = c.point;
      if (u.old >= 0) {
        hs.shear = hist_[u.old].shear;
        hs.roll = hist_[u.old].roll;
        hs.flags = hist_[u.old].flags;
      }
      dem::ContactHistory h{&hs.shear, &hs.roll, &hs.flags};
      dem::ContactOutput o;
      dem::evaluate_contact(g, law, h, o);
      if (o.touching || hs.flags) {
        out.hist.push_back(hs);
        ++out.count[k - e0];
      }
      if (!o.touching) continue;
      fi += o.force;
      ti += o.torque_i;
      const Vec3 fe = o.fn_elastic * g.n, fd = o.fn_damping * g.n;
      out.load.normal_elastic -= fe;
      out.load.normal_damping -= fd;
      out.load.tangential -= o.force - fe - fd;
      ++out.load.contacts;
      add_layer(out.layers, layer, -o.force, -((xi - xref).cross(o.force) + o.torque_i));
    }
    if (fi.squaredNorm() > 0 || ti.squaredNorm() > 0 || out.count[k - e0] > 0) {
      P.f[i] += fi;
      P.t[i] += ti;
    }
    if (fi.squaredNorm() > 0 || ti.squaredNorm() > 0) {
      ++out.load.particles_touching;
      out.load.force -= fi;
      out.load.moment -= (xi - xref).cross(fi) + ti;
    }
  }
}

void ToolContact::compute(dem::Simulation& sim) {
  bool need = !built_;
  if (!need)
    for (const Entry& e : entries_)
      if (static_cast<std::size_t>(e.i) >= sim.particles.size() || sim.particles.id[e.i] != e.id) {
        need = true;   // particles added, removed or re-sorted without a rebuild we saw
        break;
      }
  if (!need && tool_moved_beyond_half_skin(sim.skin())) {
    need = true;
    ++motion_builds_;
  }
  if (need) build_candidates(sim);

  const std::size_t ne = entries_.size();
  const int nt = (sim.params.threads > 1 && ne >= parallel_min_entries_) ? sim.params.threads : 1;
  if (static_cast<int>(parts_.size()) < nt) parts_.resize(nt);
  if (nt == 1) {
    evaluate_chunk(sim, 0, ne, parts_[0]);
  } else {
#pragma omp parallel for schedule(static, 1) num_threads(nt)
    for (int c = 0; c < nt; ++c) evaluate_chunk(sim, ne * c / nt, ne * (c + 1) / nt, parts_[c]);
  }
  // reduce in chunk order; new history in entry order
  load_ = ToolLoad{};
  load_.particles_near = ne;
  std::vector<LayerLoad> layers;
  std::vector<Hist> hist;
  for (int c = 0; c < nt; ++c) {
    const Partial& p = parts_[c];
    load_.force += p.load.force;
    load_.moment += p.load.moment;
    load_.normal_elastic += p.load.normal_elastic;
    load_.normal_damping += p.load.normal_damping;
    load_.tangential += p.load.tangential;
    load_.contacts += p.load.contacts;
    load_.particles_touching += p.load.particles_touching;
    load_.tunnelled += p.load.tunnelled;
    for (const auto& l : p.layers) {
      bool found = false;
      for (auto& m : layers)
        if (m.layer == l.layer) {
          m.force += l.force;
          m.moment += l.moment;
          m.contacts += l.contacts;
          found = true;
          break;
        }
      if (!found) layers.push_back(l);
    }
    const std::size_t e0 = ne * c / nt;
    std::size_t h = 0;
    for (std::size_t k = 0; k < p.count.size(); ++k) {
      Entry& e = entries_[e0 + k];
      e.hist_begin = static_cast<std::uint32_t>(hist.size());
      hist.insert(hist.end(), p.hist.begin() + h, p.hist.begin() + h + p.count[k]);
      h += p.count[k];
      e.hist_end = static_cast<std::uint32_t>(hist.size());
    }
  }
  std::sort(layers.begin(), layers.end(), [](const LayerLoad& a, const LayerLoad& b) { return a.layer < b.layer; });
  layers_ = std::move(layers);
  hist_ = std::move(hist);
}

std::vector<ToolContactState> ToolContact::contact_states() const {
  std::vector<ToolContactState> s;
  for (const Entry& e : entries_)
    for (std::uint32_t h = e.hist_begin; h < e.hist_end; ++h)
      s.push_back({e.id, hist_[h].key, hist_[h].shear, hist_[h].roll, hist_[h].flags});
  return s;
}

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
  o.pod<std::uint64_t>(hist_.size());
  for (const Hist& h : hist_) {
    o.pod<std::uint8_t>(static_cast<std::uint8_t>(h.key.type));
    o.pod<std::int32_t>(h.key.a);
    o.pod<std::int32_t>(h.key.b);
    o.vec(h.shear);
    o.vec(h.roll);
    o.vec(h.point);
    o.pod(h.flags);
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
  if (in.pod<std::uint64_t>() != kToolStateMagic) throw std::runtime_error("tool contact state: not a tool contact state");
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
  std::vector<Hist> hist(in.count(9 + 72 + 1));
  for (Hist& h : hist) {
    const auto t = in.pod<std::uint8_t>();
    if (t > static_cast<std::uint8_t>(FeatureType::Vertex)) throw std::runtime_error("tool contact state: bad feature type");
    h.key.type = static_cast<FeatureType>(t);
    h.key.a = in.pod<std::int32_t>();
    h.key.b = in.pod<std::int32_t>();
    h.shear = in.vec();
    h.roll = in.vec();
    h.point = in.vec();
    h.flags = in.pod<unsigned char>();
  }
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
  load_ = load;
  layers_ = std::move(layers);
  builds_ = builds;
  motion_builds_ = motion_builds;
}

}  // namespace tool
