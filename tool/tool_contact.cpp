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
  use_layout(sim);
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
  dem::HistoryStore rec(hist_rec_.layout());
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
      for (std::uint32_t h = o.hist_begin; h < o.hist_end; ++h) rec.append(hist_rec_[h]);
      e.hist_end = static_cast<std::uint32_t>(hist.size());
    }
    entries.push_back(e);
  }
  // history of particles that left the tool's reach is dropped (their contacts have ended)
  entries_ = std::move(entries);
  cand_ = std::move(cand);
  hist_ = std::move(hist);
  hist_rec_ = std::move(rec);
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
  const dem::HistoryLayout& hl = hist_rec_.layout();
  if (out.rec.layout() == hl) out.rec.clear();
  else out.rec = dem::HistoryStore(hl);
  dem::HistoryStore scratch(hl);   // the record of the contact being evaluated
  scratch.assign(1);
  std::byte* const rec = scratch[0];
  const dem::HistoryOffsets hoff = hl.offsets();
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
      if (u.old >= 0) hl.copy(hist_rec_[u.old], rec, false);
      else hl.zero(rec);
      const dem::ContactHistory h{rec, hoff};
      dem::ContactOutput o;
      dem::evaluate_contact(g, law, h, o);
      if (o.touching || !hl.empty(rec)) {
        out.hist.push_back({c.feature, c.point});
        out.rec.append(rec);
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

void ToolContact::use_layout(const dem::Simulation& sim) {
  const dem::HistoryLayout& want = sim.wall_layout();
  if (hist_rec_.layout() == want) return;
  const dem::HistoryMap map(hist_rec_.layout(), want);
  dem::HistoryStore r(want);
  r.assign(hist_rec_.size());
  for (std::size_t k = 0; k < hist_rec_.size(); ++k) map.copy(hist_rec_[k], r[k], false);
  hist_rec_ = std::move(r);
}

void ToolContact::compute(dem::Simulation& sim) {
  use_layout(sim);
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
  dem::HistoryStore rec(hist_rec_.layout());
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
      for (std::size_t m = h; m < h + p.count[k]; ++m) rec.append(p.rec[m]);
      h += p.count[k];
      e.hist_end = static_cast<std::uint32_t>(hist.size());
    }
  }
  std::sort(layers.begin(), layers.end(), [](const LayerLoad& a, const LayerLoad& b) { return a.layer < b.layer; });
  layers_ = std::move(layers);
  hist_ = std::move(hist);
  hist_rec_ = std::move(rec);
}

std::vector<ToolContactState> ToolContact::contact_states() const {
  std::vector<ToolContactState> s;
  for (const Entry& e : entries_)
    for (std::uint32_t h = e.hist_begin; h < e.hist_end; ++h)
      s.push_back({e.id, hist_[h].key, h});
  return s;
}

}  // namespace tool
