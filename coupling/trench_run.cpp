#include "coupling/trench_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace coupling {

namespace {

void put_raw(std::string& b, const void* p, std::size_t n) { b.append(static_cast<const char*>(p), n); }
template <class T>
void put(std::string& b, const T& v) {
  put_raw(b, &v, sizeof v);
}
void put_vec(std::string& b, const Vec3& v) {
  for (int k = 0; k < 3; ++k) put(b, v[k]);
}

struct Reader {
  const std::string& s;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > s.size()) throw std::runtime_error("trench run state: truncated");
    T v;
    std::memcpy(&v, s.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  Vec3 vec() {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>();
    return v;
  }
};

constexpr std::uint32_t kStateMagicV1 = 0x54524e31;   // "TRN1": no rigid-world or tool state (inexact resume)
constexpr std::uint32_t kStateMagic = 0x54524e32;     // "TRN2"

void put_block(std::string& b, const std::string& s) {
  put(b, static_cast<std::uint64_t>(s.size()));
  b += s;
}

}  // namespace

double profile_mean(const Profile& p) {
  double s = 0;
  int n = 0;
  for (double z : p.z)
    if (!std::isnan(z)) {
      s += z;
      ++n;
    }
  return n ? s / n : NAN;
}

TrenchRun::TrenchRun(dem::Simulation& sim, tool::TriangleMesh mesh, int tool_material, const TrenchBin& bin,
                     const TrenchRunParams& p)
    : sim_(sim), mesh_(std::move(mesh)), bin_(bin), p_in_(p), p_(p) {
  auto bad = [](const std::string& m) { throw std::invalid_argument("trench run: " + m); };
  mesh_report_ = tool::validate_mesh(mesh_, "tool mesh", p_.tool_density);
  if (!mesh_report_.solid || !(mesh_report_.solid->mass > 0))
    bad("the tool mesh must be closed and outward oriented (its mass properties drive the rigid body)");
  if (!(p_.depth > 0)) bad("depth must be > 0");
  if (!(p_.depth < bin_.depth)) bad("the tool depth must be less than the bin depth");
  if (!(p_.field_speed > 0)) bad("field_speed must be > 0");
  if (!(p_.accel_distance > 0) || !(p_.hold_distance > 0) || !(p_.decel_distance > 0))
    bad("accel, hold and decel distances must be > 0");
  if (!(p_.sample_interval > 0)) bad("sample_interval must be > 0");
  if (p_.stations < 1) bad("at least one station");
  const double x_end = p_.start_x + p_.accel_distance + p_.hold_distance + p_.decel_distance;
  if (x_end > bin_.length - p_.end_clearance)
    bad("the tool would stop at x = " + std::to_string(x_end) + " m, beyond the bin length " +
        std::to_string(bin_.length) + " m less the end clearance " + std::to_string(p_.end_clearance) + " m");
  if (tool_material < 0 || tool_material >= sim_.materials.size()) bad("tool material index out of range");

  for (double r : sim_.particles.radius) dmax_ = std::max(dmax_, 2 * r);
  if (dmax_ <= 0) bad("the soil bin has no particles");

  t_start_ = sim_.time;
  profile_ = SpeedProfile(SpeedProfileParams{p_.field_speed, p_.accel_distance, p_.hold_distance, p_.decel_distance, t_start_});
  const auto& bb = mesh_report_.bounds;
  pose0_ = Pose::Identity();
  pose0_.translation() = Vec3(p_.start_x, 0, -p_.depth - bb.min().z());
  // mount (load sensor) on the top of the tool, above its centre of mass
  body_ = ShovelBody::from(*mesh_report_.solid);
  mount_tool_ = Vec3(body_.com_tool.x(), 0, bb.max().z());
  derive_params();

  for (double m : sim_.particles.mass) mass_start_ += m;
  n_start_ = sim_.particles.size();
  const ProfileOptions po = profile_options();
  for (double sx : stations_x_) before_.push_back(surface_profile(sim_.particles.x, sim_.particles.radius, sx, po));

  tool_ = std::make_unique<tool::ToolContact>(mesh_, tool_material);
  make_world(pose0_, t_start_);
  acc_t0_ = t_start_;
}

TrenchRun::~TrenchRun() = default;

void TrenchRun::derive_params() {
  p_ = p_in_;
  if (p_.station_half_window <= 0) p_.station_half_window = 0.75 * dmax_;
  if (p_.profile_bin_width <= 0) p_.profile_bin_width = dmax_;
  if (p_.ridge_search <= 0) p_.ridge_search = 0.5 * bin_.width;
  if (p_.wall_margin <= 0) p_.wall_margin = dmax_;
  // stations in the data zone where the whole tool has passed at the end
  const double x_end = p_.start_x + p_.accel_distance + p_.hold_distance + p_.decel_distance;
  const double rear = mesh_report_.bounds.min().x();   // tool frame, <= 0
  double s0 = std::max(zone_x0(), p_.station_half_window);
  double s1 = std::min({zone_x1(), x_end + rear - p_.station_half_window, bin_.length - p_.station_half_window});
  if (!(s1 > s0))
    throw std::invalid_argument(
        "trench run: no room for stations: the data zone must lie where the whole tool has passed at the end");
  stations_x_ = random_stations(s0, s1, p_.stations, p_.station_seed);
}

ProfileOptions TrenchRun::profile_options() const {
  ProfileOptions o;
  o.half_window = p_.station_half_window;
  o.bin_width = p_.profile_bin_width;
  o.y_min = -0.5 * bin_.width + p_.wall_margin;
  o.y_max = 0.5 * bin_.width - p_.wall_margin;
  return o;
}

MeasureOptions TrenchRun::measure_options(double z0) const {
  MeasureOptions o;
  o.z0 = z0;
  o.centre_y = 0;
  o.ridge_search = p_.ridge_search;
  return o;
}

void TrenchRun::make_world(const Pose& tool_pose, double t, const std::string* world_state) {
  RigidWorldParams w;
  w.shovel = body_;
  w.tool_pose = tool_pose;
  w.mount_tool = mount_tool_;
  w.gravity = sim_.params.gravity;
  w.profile = profile_;
  w.start_time = t;
  w.substeps = std::max(1, p_.substeps);
  w.joint_erp = p_.joint_erp;
  coupler_.reset();
  world_ = std::make_unique<RigidWorld>(w);
  if (world_state) world_->restore_state(*world_state);
  coupler_ = std::make_unique<Coupler>(sim_, *tool_, *world_);
}

Pose TrenchRun::tool_pose() const { return world_->tool_pose(); }
double TrenchRun::tool_x() const { return world_->tool_pose().translation().x(); }

double TrenchRun::end_time() const { return profile_.end_time() + p_.settle_after; }
bool TrenchRun::done() const { return sim_.time >= end_time() - 0.5 * sim_.params.dt; }
bool TrenchRun::in_zone(double t) const { return t > profile_.accel_end() && t <= profile_.hold_end(); }

void TrenchRun::remove_escaped() {
  auto& P = sim_.particles;
  std::vector<char> flag(P.size(), 0);
  std::size_t n = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!(P.x[i].z() <= p_.escape_height)) {   // also catches NaN
      flag[i] = 1;
      ++n;
      mass_escaped_ += P.mass[i];
    }
  if (!n) return;
  P.remove_if(flag);
  escaped_ += n;
  sim_.invalidate_lists();
  lists_dirty_ = true;
}

void TrenchRun::step() {
  coupler_->step();
  lists_dirty_ = false;   // the step rebuilt the lists if particles had been removed
  ++steps_;
  const tool::ToolLoad& L = tool_->load();
  const Vec3 sensor = world_->sensor_force();
  acc_sensor_ += sensor;
  acc_soil_ += L.force;
  ++acc_n_;
  const double t = sim_.time;
  if (in_zone(t)) {
    ++zone_n_;
    z_sensor_ += sensor;
    z_soil_ += L.force;
    z_ne_ += L.normal_elastic;
    z_nd_ += L.normal_damping;
    z_tan_ += L.tangential;
    z_contacts_ += static_cast<double>(L.contacts);
    for (const auto& ll : tool_->layer_loads()) {
      auto it = z_layer_.try_emplace(ll.layer, Vec3::Zero()).first;
      it->second += ll.force;
      z_layer_contacts_[ll.layer] += static_cast<double>(ll.contacts);
    }
  }
  if (t - acc_t0_ >= p_.sample_interval - 0.5 * sim_.params.dt || done()) {
    ForceSample s;
    s.t = 0.5 * (acc_t0_ + t);
    s.tool_x = tool_x();
    s.sensor = acc_sensor_ / static_cast<double>(acc_n_);
    s.soil = acc_soil_ / static_cast<double>(acc_n_);
    trace_.push_back(s);
    acc_sensor_.setZero();
    acc_soil_.setZero();
    acc_n_ = 0;
    acc_t0_ = t;
  }
  if (steps_ % 100 == 0) remove_escaped();
}

TrenchResults TrenchRun::partial() const {
  TrenchResults r;
  r.zone_t0 = profile_.accel_end();
  r.zone_t1 = profile_.hold_end();
  r.zone_x0 = zone_x0();
  r.zone_x1 = zone_x1();
  r.zone_steps = zone_n_;
  r.tool_mass = body_.mass;
  const double g = -sim_.params.gravity.z();
  if (zone_n_ > 0) {
    const double n = static_cast<double>(zone_n_);
    r.sensor.mean = z_sensor_ / n;
    r.soil.mean = z_soil_ / n;
    r.normal_elastic = z_ne_ / n;
    r.normal_damping = z_nd_ / n;
    r.tangential = z_tan_ / n;
    r.mean_contacts = z_contacts_ / n;
    for (const auto& [k, v] : z_layer_) r.layer_force[k] = v / n;
    for (const auto& [k, v] : z_layer_contacts_) r.layer_contacts[k] = v / n;
    // std over the samples in the zone
    Vec3 s1 = Vec3::Zero(), s2 = Vec3::Zero(), q1 = Vec3::Zero(), q2 = Vec3::Zero();
    std::size_t m = 0;
    for (const auto& s : trace_)
      if (s.t > r.zone_t0 && s.t <= r.zone_t1) {
        ++m;
        s1 += s.sensor;
        s2 += s.sensor.cwiseProduct(s.sensor);
        q1 += s.soil;
        q2 += s.soil.cwiseProduct(s.soil);
      }
    r.zone_samples = m;
    if (m > 1) {
      const double dm = static_cast<double>(m);
      for (int k = 0; k < 3; ++k) {
        r.sensor.std[k] = std::sqrt(std::max(0.0, (s2[k] - s1[k] * s1[k] / dm) / (dm - 1)));
        r.soil.std[k] = std::sqrt(std::max(0.0, (q2[k] - q1[k] * q1[k] / dm) / (dm - 1)));
      }
    }
    r.draft = r.sensor.mean.x();
    r.draft_std = r.sensor.std.x();
    r.draft_dem = -r.soil.mean.x();
    r.draft_agreement = std::abs(r.draft - r.draft_dem) / std::max(1e-300, std::abs(r.draft_dem));
    r.vertical = -r.sensor.mean.z() + body_.mass * g;
    r.vertical_std = r.sensor.std.z();
    r.vertical_dem = r.soil.mean.z();
  }
  r.particles_start = n_start_;
  r.particles_end = sim_.particles.size();
  r.escaped = escaped_;
  r.mass_start = mass_start_;
  for (double mm : sim_.particles.mass) r.mass_end += mm;
  r.mass_escaped = mass_escaped_;
  r.steps = steps_;
  r.sim_time = sim_.time - t_start_;
  return r;
}

TrenchResults TrenchRun::finish() {
  remove_escaped();
  TrenchResults r = partial();
  const ProfileOptions po = profile_options();
  double w = 0, h = 0, hl = 0, hr = 0, ta = 0, ra = 0;
  int nv = 0, nl = 0, nr = 0;
  for (std::size_t k = 0; k < stations_x_.size(); ++k) {
    StationResult s;
    s.before = before_[k];
    s.after = surface_profile(sim_.particles.x, sim_.particles.radius, stations_x_[k], po);
    s.z0 = profile_mean(s.before);
    s.measure = measure_profile(s.after, measure_options(s.z0));
    if (s.measure.valid) {
      ++nv;
      w += s.measure.width;
      ta += s.measure.trench_area;
      ra += s.measure.ridge_area;
      if (!std::isnan(s.measure.ridge_left)) {
        hl += s.measure.ridge_left;
        ++nl;
      }
      if (!std::isnan(s.measure.ridge_right)) {
        hr += s.measure.ridge_right;
        ++nr;
      }
    }
    r.stations.push_back(std::move(s));
  }
  r.valid_stations = nv;
  if (nv) {
    r.trench_width = w / nv;
    r.trench_area = ta / nv;
    r.ridge_area = ra / nv;
  }
  if (nl) r.ridge_left = hl / nl;
  if (nr) r.ridge_right = hr / nr;
  if (nl + nr) {
    h = hl + hr;
    r.ridge_height = h / (nl + nr);
  }
  return r;
}

std::string TrenchRun::serialize_state() const {
  if (lists_dirty_) throw std::logic_error("trench run: serialize_state() while the lists are stale (see can_checkpoint())");
  std::string b;
  put(b, kStateMagic);
  put(b, t_start_);
  put(b, sim_.time);
  put(b, dmax_);
  put(b, static_cast<std::uint64_t>(trace_.size()));
  for (const auto& s : trace_) {
    put(b, s.t);
    put(b, s.tool_x);
    put_vec(b, s.sensor);
    put_vec(b, s.soil);
  }
  put_vec(b, acc_sensor_);
  put_vec(b, acc_soil_);
  put(b, acc_n_);
  put(b, acc_t0_);
  put(b, zone_n_);
  for (const Vec3* v : {&z_sensor_, &z_soil_, &z_ne_, &z_nd_, &z_tan_}) put_vec(b, *v);
  put(b, z_contacts_);
  put(b, static_cast<std::uint64_t>(z_layer_.size()));
  for (const auto& [k, v] : z_layer_) {
    put(b, static_cast<std::int32_t>(k));
    put_vec(b, v);
    auto it = z_layer_contacts_.find(k);
    put(b, it == z_layer_contacts_.end() ? 0.0 : it->second);
  }
  put(b, static_cast<std::uint64_t>(n_start_));
  put(b, static_cast<std::uint64_t>(escaped_));
  put(b, mass_start_);
  put(b, mass_escaped_);
  put(b, steps_);
  put(b, static_cast<std::uint64_t>(before_.size()));
  for (const auto& pr : before_) {
    put(b, pr.station_x);
    put(b, static_cast<std::uint64_t>(pr.y.size()));
    for (std::size_t i = 0; i < pr.y.size(); ++i) {
      put(b, pr.y[i]);
      put(b, pr.z[i]);
    }
  }
  put_block(b, world_->serialize_state());
  put_block(b, tool_->serialize_state());
  return b;
}

void TrenchRun::restore_state(const std::string& s) {
  Reader r{s};
  const auto magic = r.get<std::uint32_t>();
  if (magic == kStateMagicV1)
    throw std::runtime_error("trench run state: written by an older version that did not save the rigid world and the "
                             "tool's contact history (its resume was not exact); run the case again without --resume");
  if (magic != kStateMagic) throw std::runtime_error("trench run state: not a trench run state");
  const double t0 = r.get<double>();
  const double t = r.get<double>();
  if (t != sim_.time) throw std::runtime_error("trench run state: its time differs from the DEM state's");
  if (!(t0 <= t)) throw std::runtime_error("trench run state: start time after the saved time");
  const double dmax = r.get<double>();
  if (!(dmax > 0 && std::isfinite(dmax))) throw std::runtime_error("trench run state: bad particle diameter");
  // the run started at t0 (the caller constructed this object on the restored, mid-run state)
  t_start_ = t0;
  {
    SpeedProfileParams sp = profile_.params();
    sp.start_time = t0;
    profile_ = SpeedProfile(sp);
  }
  // the measurement defaults and stations of the run's start (the largest particle may have left)
  dmax_ = dmax;
  derive_params();
  const auto nt = r.get<std::uint64_t>();
  if (nt > s.size()) throw std::runtime_error("trench run state: corrupt trace length");
  trace_.resize(nt);
  for (auto& x : trace_) {
    x.t = r.get<double>();
    x.tool_x = r.get<double>();
    x.sensor = r.vec();
    x.soil = r.vec();
  }
  acc_sensor_ = r.vec();
  acc_soil_ = r.vec();
  acc_n_ = r.get<long long>();
  acc_t0_ = r.get<double>();
  zone_n_ = r.get<long long>();
  for (Vec3* v : {&z_sensor_, &z_soil_, &z_ne_, &z_nd_, &z_tan_}) *v = r.vec();
  z_contacts_ = r.get<double>();
  const auto nlay = r.get<std::uint64_t>();
  if (nlay > 1000) throw std::runtime_error("trench run state: corrupt layer count");
  z_layer_.clear();
  z_layer_contacts_.clear();
  for (std::uint64_t k = 0; k < nlay; ++k) {
    const int L = r.get<std::int32_t>();
    z_layer_[L] = r.vec();
    z_layer_contacts_[L] = r.get<double>();
  }
  n_start_ = r.get<std::uint64_t>();
  escaped_ = r.get<std::uint64_t>();
  mass_start_ = r.get<double>();
  mass_escaped_ = r.get<double>();
  steps_ = r.get<long long>();
  const auto nb = r.get<std::uint64_t>();
  if (nb != stations_x_.size()) throw std::runtime_error("trench run state: station count differs from the case");
  before_.assign(nb, Profile{});
  for (auto& pr : before_) {
    pr.station_x = r.get<double>();
    const auto n = r.get<std::uint64_t>();
    if (n > s.size()) throw std::runtime_error("trench run state: corrupt profile");
    pr.y.resize(n);
    pr.z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      pr.y[i] = r.get<double>();
      pr.z[i] = r.get<double>();
    }
  }
  auto block = [&]() {
    const auto n = r.get<std::uint64_t>();
    if (n > s.size() - r.pos) throw std::runtime_error("trench run state: truncated");
    std::string b = s.substr(r.pos, n);
    r.pos += n;
    return b;
  };
  const std::string world_state = block(), tool_state = block();
  if (r.pos != s.size()) throw std::runtime_error("trench run state: trailing bytes");
  // the world as the run's start built it (same joint frames, mount and clock origin), then its
  // saved state; the tool's carried state once the coupler has attached it
  make_world(pose0_, t0, &world_state);
  if (world_->time() != t) throw std::runtime_error("trench run state: the rigid world's clock differs from the DEM's");
  tool_->restore_state(tool_state);
  lists_dirty_ = false;
}

}  // namespace coupling
