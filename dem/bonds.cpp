#include "dem/bonds.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include "dem/neighbor.hpp"

namespace dem {

namespace {

double unit_draw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

constexpr char kMagic[8] = {'T', 'R', 'B', 'O', 'N', 'D', 'S', '2'};
// Version 2 adds per bond max_distance and the separated flag; version 1 states (saved before the
// separation rule) load with max_distance taken from the current interaction table.
constexpr std::uint32_t kVersion = 2;

struct Writer {
  std::string s;
  template <class T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    s.append(p, sizeof(T));
  }
  void vec(const Vec3& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
};

struct Reader {
  const std::string& s;
  std::size_t pos = 0;
  [[noreturn]] void fail(const std::string& m) const { throw std::runtime_error("bond state: " + m); }
  template <class T>
  T get() {
    if (pos + sizeof(T) > s.size()) fail("truncated data");
    T v;
    std::memcpy(&v, s.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  double num() {
    const double v = get<double>();
    if (!std::isfinite(v)) fail("non-finite value");
    return v;
  }
  Vec3 vec() {
    const double x = num(), y = num(), z = num();
    return Vec3(x, y, z);
  }
};

}  // namespace

BondModel::BondModel(Simulation& sim, std::uint64_t seed) : sim_(sim), seed_(seed) {
  sim_.add_force_provider([this](Simulation&) { add_forces(); });
  sim_.add_rebuild_listener([this](Simulation&, const std::vector<Index>& m) { on_rebuild(m); });
  // The stable step counts bond limits only where bonds can act (dem/timestep.hpp): before
  // formation where a formation time is set (formation by an explicit form_bonds() re-checks),
  // afterwards the material pairs that hold an active bond.
  sim_.set_bond_scope([this](int a, int b) { return can_bond(a, b); });
}

bool BondModel::can_bond(int a, int b) const {
  if (!formed_flag_) return formation_time_ >= 0;
  const ParticleStore& p = sim_.particles;
  const int lo = std::min(a, b), hi = std::max(a, b);
  for (const Bond& bd : bonds_) {
    if (bd.status != BondStatus::Active || bd.ia < 0 || bd.ib < 0) continue;
    const int ma = p.material[bd.ia], mb = p.material[bd.ib];
    if (std::min(ma, mb) == lo && std::max(ma, mb) == hi) return true;
  }
  return false;
}

std::size_t BondModel::form_bonds() {
  if (formed_flag_) return 0;
  formed_flag_ = true;
  const ParticleStore& p = sim_.particles;
  const MaterialTable& mats = sim_.materials;
  const std::size_t n = p.size();
  const int nm = mats.size();
  // the largest reach of any bonded pair of materials
  double fmax = 0, rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  for (int a = 0; a < nm; ++a)
    for (int b = 0; b < nm; ++b)
      if (mats.has_interaction(a, b) && mats.law(a, b).bond.enabled)
        fmax = std::max(fmax, mats.law(a, b).bond.contact_radius_factor);
  if (fmax <= 0 || n < 2) return 0;

  struct Cand {
    Id a, b;
    Index ia, ib;
  };
  std::vector<Cand> cand;
  CellGrid grid;
  const PeriodicBox& box = sim_.params.periodic;
  std::vector<Vec3> xw(p.x);   // positions in the periodic box (they may stand outside between rebuilds)
  if (box.any())
    for (auto& xi : xw) xi = box.wrap(xi);
  grid.build(xw, 2 * rmax * fmax, box.any() ? &box : nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    grid.cell_coords(xw[i], cx, cy, cz);
    grid.for_each_adjacent(cx, cy, cz, [&](int c) {
      for (std::int32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
        const Index j = grid.items[k];
        if (static_cast<std::size_t>(j) <= i) continue;
        if (!mats.has_interaction(p.material[i], p.material[j])) continue;
        const BondParams& bp = mats.law(p.material[i], p.material[j]).bond;
        if (!bp.enabled) continue;
        const double reach = (p.radius[i] + p.radius[j]) * bp.contact_radius_factor;
        if (box.min_image(p.x[i] - p.x[j]).squaredNorm() > reach * reach) continue;
        if (p.id[i] < p.id[j]) cand.push_back({p.id[i], p.id[j], static_cast<Index>(i), j});
        else cand.push_back({p.id[j], p.id[i], j, static_cast<Index>(i)});
      }
    });
  }
  std::sort(cand.begin(), cand.end(), [](const Cand& u, const Cand& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  std::mt19937_64 rng(seed_);
  bonds_.clear();
  bonds_.reserve(cand.size());
  for (const Cand& c : cand) {
    const double u1 = unit_draw(rng), u2 = unit_draw(rng);
    const BondParams& bp = mats.law(p.material[c.ia], p.material[c.ib]).bond;
    const double ks = 1 + bp.stiffness_spread * (2 * u1 - 1);
    const double ss = 1 + bp.strength_spread * (2 * u2 - 1);
    Bond b;
    b.a = c.a;
    b.b = c.b;
    b.ia = c.ia;
    b.ib = c.ib;
    b.coeffs.Rb = bp.disk_scale * std::min(p.radius[c.ia], p.radius[c.ib]);
    b.coeffs.Sn = bp.normal_stiffness * ks;
    b.coeffs.St = bp.shear_stiffness * ks;
    b.coeffs.sigma_max = bp.normal_strength * ss;
    b.coeffs.tau_max = bp.shear_strength * ss;
    b.coeffs.max_distance = bp.break_on_separation ? (p.radius[c.ia] + p.radius[c.ib]) * bp.contact_radius_factor : 0.0;
    const Vec3 d = box.min_image(p.x[c.ia] - p.x[c.ib]);
    const double dist = d.norm();
    b.state.axis = dist > 0 ? Vec3(d / dist) : Vec3::UnitX();
    bonds_.push_back(b);
  }
  formed_ = bonds_.size();
  broken_ = 0;
  broken_sep_ = 0;
  broken_by_layer_.clear();
  broken_by_pair_.clear();
  recount();
  bf_.assign(bonds_.size(), Vec3::Zero());
  bta_.assign(bonds_.size(), Vec3::Zero());
  btb_.assign(bonds_.size(), Vec3::Zero());
  build_adjacency();
  sim_.recheck_time_step();   // the bonds' limits now count: an unsafe dt is refused
  return bonds_.size();
}

void BondModel::recount() {
  active_ = 0;
  for (const Bond& b : bonds_) active_ += b.status == BondStatus::Active;
}

void BondModel::build_adjacency() {
  const std::size_t n = sim_.particles.size();
  adj_start_.assign(n + 1, 0);
  for (const Bond& b : bonds_) {
    if (b.status != BondStatus::Active) continue;
    ++adj_start_[b.ia + 1];
    ++adj_start_[b.ib + 1];
  }
  for (std::size_t i = 0; i < n; ++i) adj_start_[i + 1] += adj_start_[i];
  adj_.resize(adj_start_[n]);
  std::vector<std::uint32_t> fill(adj_start_.begin(), adj_start_.end() - 1);
  for (std::size_t k = 0; k < bonds_.size(); ++k) {
    const Bond& b = bonds_[k];
    if (b.status != BondStatus::Active) continue;
    adj_[fill[b.ia]++] = static_cast<std::uint32_t>(2 * k);
    adj_[fill[b.ib]++] = static_cast<std::uint32_t>(2 * k + 1);
  }
}

void BondModel::resolve_by_id() {
  const ParticleStore& p = sim_.particles;
  std::vector<std::pair<Id, Index>> by_id(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) by_id[i] = {p.id[i], static_cast<Index>(i)};
  std::sort(by_id.begin(), by_id.end());
  auto find = [&](Id id) -> Index {
    auto it = std::lower_bound(by_id.begin(), by_id.end(), std::pair<Id, Index>{id, -1});
    return it != by_id.end() && it->first == id ? it->second : -1;
  };
  for (Bond& b : bonds_) {
    if (b.status == BondStatus::Orphaned) continue;
    b.ia = find(b.a);
    b.ib = find(b.b);
    if ((b.ia < 0 || b.ib < 0) && b.status == BondStatus::Active) b.status = BondStatus::Orphaned;
  }
  recount();
}

void BondModel::on_rebuild(const std::vector<Index>& new_of_old) {
  if (bonds_.empty()) return;
  const ParticleStore& p = sim_.particles;
  const Index n = static_cast<Index>(p.size());
  bool ok = true;
  for (Bond& b : bonds_) {
    if (b.status == BondStatus::Orphaned || b.ia < 0 || b.ib < 0) continue;
    if (!new_of_old.empty()) {
      if (b.ia < static_cast<Index>(new_of_old.size()) && b.ib < static_cast<Index>(new_of_old.size())) {
        b.ia = new_of_old[b.ia];
        b.ib = new_of_old[b.ib];
      } else {
        ok = false;
      }
    }
    if (ok && (b.ia >= n || b.ib >= n || p.id[b.ia] != b.a || p.id[b.ib] != b.b)) ok = false;
  }
  if (!ok) resolve_by_id();
  build_adjacency();
}

void BondModel::count_break(const Bond& b) {
  ++broken_;
  --active_;
  broken_sep_ += b.separated;
  const ParticleStore& p = sim_.particles;
  const bool has = p.layer.size() == p.size();
  const int la = has ? p.layer[b.ia] : -1, lb = has ? p.layer[b.ib] : -1;
  ++broken_by_pair_[{std::min(la, lb), std::max(la, lb)}];
  const int low = la < 0 ? lb : (lb < 0 ? la : std::min(la, lb));
  if (low >= 0) {
    if (broken_by_layer_.size() <= static_cast<std::size_t>(low)) broken_by_layer_.resize(low + 1, 0);
    ++broken_by_layer_[low];
  }
}

void BondModel::add_forces() {
  if (!formed_flag_) {
    if (formation_time_ >= 0 && sim_.time >= formation_time_) form_bonds();
    return;   // bonds start from zero force: the first increment comes with the next step
  }
  const std::size_t nb = bonds_.size();
  if (nb == 0 || active_ == 0) return;
  ParticleStore& p = sim_.particles;
  const std::size_t n = p.size();
  if (adj_start_.size() != n + 1) build_adjacency();
  const int nt = n >= sim_.params.parallel_min_particles ? sim_.params.threads : 1;
  const double dt = sim_.params.dt, now = sim_.time;
  const Vec3* x = p.x.data();
  const Vec3* v = p.v.data();
  const Vec3* w = p.w.data();
  const double* rad = p.radius.data();
  const PeriodicBox& box = sim_.params.periodic;
  const bool periodic = box.any();
  std::size_t nbreak = 0;
  std::vector<unsigned char>& just = just_;
  just.assign(nb, 0);
#pragma omp parallel for schedule(static) reduction(+ : nbreak) num_threads(nt)
  for (std::size_t k = 0; k < nb; ++k) {
    Bond& b = bonds_[k];
    if (b.status != BondStatus::Active) continue;
    const Index i = b.ia, j = b.ib;
    const Vec3 d = periodic ? box.min_image(x[i] - x[j]) : Vec3(x[i] - x[j]);
    const double dist = d.norm();
    terms::BondGeometry g;
    g.n = d / dist;
    const double delta = rad[i] + rad[j] - dist;
    g.li = rad[i] - 0.5 * delta;
    g.lj = rad[j] - 0.5 * delta;
    g.v_rel = v[i] - v[j] - (g.li * w[i] + g.lj * w[j]).cross(g.n);
    g.w_rel = w[i] - w[j];
    g.spin = 0.5 * (w[i] + w[j]).dot(g.n);
    g.dt = dt;
    g.dist = dist;
    terms::BondResult out;
    terms::BondV2::update(g, b.coeffs, b.state, out);
    b.sigma = out.sigma;
    b.tau = out.tau;
    bf_[k] = out.force;
    bta_[k] = out.torque_i;
    btb_[k] = out.torque_j;
    if (out.broken) {
      b.status = BondStatus::Broken;
      b.broken_time = now;
      b.separated = out.separated;
      just[k] = 1;
      ++nbreak;
    }
  }
  if (nbreak > 0)
    for (std::size_t k = 0; k < nb; ++k)
      if (just[k]) count_break(bonds_[k]);
  Vec3* f = p.f.data();
  Vec3* t = p.t.data();
#pragma omp parallel for schedule(static) num_threads(nt)
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t e0 = adj_start_[i], e1 = adj_start_[i + 1];
    if (e0 == e1) continue;
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (std::uint32_t e = e0; e < e1; ++e) {
      const std::uint32_t k = adj_[e] >> 1;
      if (adj_[e] & 1u) {
        fi -= bf_[k];
        ti += btb_[k];
      } else {
        fi += bf_[k];
        ti += bta_[k];
      }
    }
    f[i] += fi;
    t[i] += ti;
  }
}

std::vector<int> BondModel::bonds_of_particle() const {
  std::vector<int> c(sim_.particles.size(), 0);
  for (const Bond& b : bonds_)
    if (b.status == BondStatus::Active) {
      ++c[b.ia];
      ++c[b.ib];
    }
  return c;
}

double BondModel::bonds_per_particle() const {
  const std::size_t n = sim_.particles.size();
  return n ? 2.0 * static_cast<double>(active_) / static_cast<double>(n) : 0.0;
}

std::vector<double> BondModel::damage() const {
  const std::size_t n = sim_.particles.size();
  std::vector<double> total(n, 0), broken(n, 0);
  for (const Bond& b : bonds_) {
    if (b.status == BondStatus::Orphaned) continue;
    const double br = b.status == BondStatus::Broken ? 1.0 : 0.0;
    for (Index i : {b.ia, b.ib})
      if (i >= 0 && static_cast<std::size_t>(i) < n) {
        total[i] += 1;
        broken[i] += br;
      }
  }
  for (std::size_t i = 0; i < n; ++i) broken[i] = total[i] > 0 ? broken[i] / total[i] : 0.0;
  return broken;
}

std::vector<BondStress> BondModel::stresses() const {
  std::vector<BondStress> s;
  s.reserve(bonds_.size());
  for (const Bond& b : bonds_)
    s.push_back({b.a, b.b, b.sigma, b.tau, b.sigma / b.coeffs.sigma_max, b.tau / b.coeffs.tau_max, b.status});
  return s;
}

std::string BondModel::serialize() const {
  Writer w;
  w.s.append(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(seed_);
  w.put(formation_time_);
  w.put(static_cast<unsigned char>(formed_flag_));
  w.put(static_cast<std::uint64_t>(formed_));
  w.put(static_cast<std::uint64_t>(broken_));
  w.put(static_cast<std::uint64_t>(bonds_.size()));
  for (const Bond& b : bonds_) {
    w.put(b.a);
    w.put(b.b);
    w.put(b.coeffs.Rb);
    w.put(b.coeffs.Sn);
    w.put(b.coeffs.St);
    w.put(b.coeffs.sigma_max);
    w.put(b.coeffs.tau_max);
    w.vec(b.state.axis);
    w.vec(b.state.Fn);
    w.vec(b.state.Ft);
    w.vec(b.state.Mn);
    w.vec(b.state.Mt);
    w.put(b.sigma);
    w.put(b.tau);
    w.put(b.broken_time);
    w.put(static_cast<unsigned char>(b.status));
    w.put(b.coeffs.max_distance);
    w.put(static_cast<unsigned char>(b.separated));
  }
  w.put(static_cast<std::uint64_t>(broken_by_pair_.size()));
  for (const auto& [k, c] : broken_by_pair_) {
    w.put(static_cast<std::int32_t>(k.first));
    w.put(static_cast<std::int32_t>(k.second));
    w.put(static_cast<std::uint64_t>(c));
  }
  return w.s;
}

void BondModel::deserialize(const std::string& data) {
  Reader r{data};
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    r.fail("not a bond state (bad magic)");
  r.pos = sizeof kMagic;
  const auto version = r.get<std::uint32_t>();
  if (version != kVersion && version != 1)
    r.fail("format version " + std::to_string(version) + ", expected 1 or " + std::to_string(kVersion));
  const auto seed = r.get<std::uint64_t>();
  const double ftime = r.num();
  const auto fflag = r.get<unsigned char>();
  if (fflag > 1) r.fail("bad formation flag");
  const auto nformed = r.get<std::uint64_t>();
  const auto nbroken = r.get<std::uint64_t>();
  const auto nb = r.get<std::uint64_t>();
  const std::size_t per_bond = 2 * 8 + 5 * 8 + 15 * 8 + 3 * 8 + 1 + (version >= 2 ? 9 : 0);
  if (nb > (data.size() - r.pos) / per_bond) r.fail("bond count " + std::to_string(nb) + " exceeds the data");
  if (nformed != nb) r.fail("formed count does not match the bond list");
  if (!fflag && nb) r.fail("bonds present but not formed");
  std::vector<Bond> bonds(nb);
  std::uint64_t nbr = 0;
  for (auto& b : bonds) {
    b.a = r.get<Id>();
    b.b = r.get<Id>();
    if (!(b.a < b.b)) r.fail("bond ids not ordered (a < b)");
    b.coeffs.Rb = r.num();
    b.coeffs.Sn = r.num();
    b.coeffs.St = r.num();
    b.coeffs.sigma_max = r.num();
    b.coeffs.tau_max = r.num();
    if (!(b.coeffs.Rb > 0 && b.coeffs.Sn > 0 && b.coeffs.St > 0 && b.coeffs.sigma_max > 0 && b.coeffs.tau_max > 0))
      r.fail("bond parameters must be > 0");
    b.state.axis = r.vec();
    if (std::abs(b.state.axis.norm() - 1) > 1e-9) r.fail("bond axis is not a unit vector");
    b.state.Fn = r.vec();
    b.state.Ft = r.vec();
    b.state.Mn = r.vec();
    b.state.Mt = r.vec();
    b.sigma = r.num();
    b.tau = r.num();
    b.broken_time = r.num();
    const auto st = r.get<unsigned char>();
    if (st > 2) r.fail("bad bond status");
    b.status = static_cast<BondStatus>(st);
    nbr += b.status == BondStatus::Broken;
    if (version >= 2) {
      b.coeffs.max_distance = r.num();
      if (!(b.coeffs.max_distance >= 0)) r.fail("bond max_distance must be >= 0");
      const auto sep = r.get<unsigned char>();
      if (sep > 1 || (sep && b.status != BondStatus::Broken)) r.fail("bad bond separated flag");
      b.separated = sep != 0;
    } else {
      b.coeffs.max_distance = -1;   // filled from the interaction table below
    }
  }
  if (nbr != nbroken) r.fail("broken count does not match the bond list");
  std::map<std::pair<int, int>, std::size_t> layers;
  const auto nl = r.get<std::uint64_t>();
  if (nl > data.size()) r.fail("bad layer table size");
  std::uint64_t lsum = 0;
  for (std::uint64_t k = 0; k < nl; ++k) {
    const int l0 = r.get<std::int32_t>(), l1 = r.get<std::int32_t>();
    const auto c = r.get<std::uint64_t>();
    if (l0 > l1 || l0 < -1) r.fail("bad layer pair");
    layers[{l0, l1}] = c;
    lsum += c;
  }
  if (lsum != nbroken) r.fail("broken-by-layer table does not sum to the broken count");
  if (r.pos != data.size()) r.fail("trailing data");
  // ids must exist for every active bond
  const ParticleStore& p = sim_.particles;
  std::vector<Id> ids(p.id);
  std::sort(ids.begin(), ids.end());
  for (const auto& b : bonds)
    if (b.status == BondStatus::Active &&
        (!std::binary_search(ids.begin(), ids.end(), b.a) || !std::binary_search(ids.begin(), ids.end(), b.b)))
      r.fail("bond " + std::to_string(b.a) + "-" + std::to_string(b.b) + " refers to a particle id not in the simulation");
  seed_ = seed;
  formation_time_ = ftime;
  formed_flag_ = fflag != 0;
  bonds_ = std::move(bonds);
  formed_ = nformed;
  broken_ = nbroken;
  broken_by_pair_ = std::move(layers);
  broken_by_layer_.clear();
  for (const auto& [k, c] : broken_by_pair_) {
    const int low = k.first < 0 ? k.second : k.first;
    if (low < 0) continue;
    if (broken_by_layer_.size() <= static_cast<std::size_t>(low)) broken_by_layer_.resize(low + 1, 0);
    broken_by_layer_[low] += c;
  }
  resolve_by_id();
  broken_sep_ = 0;
  for (Bond& b : bonds_) {
    broken_sep_ += b.separated;
    if (b.coeffs.max_distance >= 0) continue;
    b.coeffs.max_distance = 0;
    if (b.ia < 0 || b.ib < 0) continue;
    const BondParams& bp = sim_.materials.law(p.material[b.ia], p.material[b.ib]).bond;
    if (bp.break_on_separation) b.coeffs.max_distance = (p.radius[b.ia] + p.radius[b.ib]) * bp.contact_radius_factor;
  }
  bf_.assign(bonds_.size(), Vec3::Zero());
  bta_.assign(bonds_.size(), Vec3::Zero());
  btb_.assign(bonds_.size(), Vec3::Zero());
  build_adjacency();
  sim_.recheck_time_step();
}

}  // namespace dem
