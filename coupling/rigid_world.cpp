#include "coupling/rigid_world.hpp"

#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

static_assert(sizeof(btScalar) == 8, "Bullet must be the double-precision build (DESIGN.md §8)");

namespace coupling {

namespace {
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btTransform bt(const Pose& p) {
  const Mat3 R = p.linear();
  btMatrix3x3 m(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(m, bt(Vec3(p.translation())));
}
Pose eig(const btTransform& t) {
  Pose p = Pose::Identity();
  const btMatrix3x3& m = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.linear()(r, c) = m[r][c];
  p.translation() = eig(t.getOrigin());
  return p;
}
[[noreturn]] void bad(const std::string& m) { throw std::invalid_argument("rigid world: " + m); }

// Checkpoint bytes: raw doubles, in a fixed order (see serialize_state()).
struct Out {
  std::string b;
  void d(double v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void u(std::uint64_t v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void v(const btVector3& x) {
    for (int k = 0; k < 3; ++k) d(x[k]);
  }
  void v(const Vec3& x) {
    for (int k = 0; k < 3; ++k) d(x[k]);
  }
  void t(const btTransform& x) {
    const btMatrix3x3& m = x.getBasis();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) d(m[r][c]);
    v(x.getOrigin());
  }
};
struct In {
  const std::string& b;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > b.size()) throw std::runtime_error("rigid world state: truncated");
    T x;
    std::memcpy(&x, b.data() + pos, sizeof x);
    pos += sizeof x;
    return x;
  }
  double d() {
    const double x = get<double>();
    if (!std::isfinite(x)) throw std::runtime_error("rigid world state: a non-finite value");
    return x;
  }
  btVector3 bv() {
    const double x = d(), y = d(), z = d();
    return btVector3(x, y, z);
  }
  Vec3 ev() {
    const double x = d(), y = d(), z = d();
    return Vec3(x, y, z);
  }
  btTransform t() {
    double m[9];
    for (double& x : m) x = d();
    const btVector3 o = bv();
    return btTransform(btMatrix3x3(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]), o);
  }
};
constexpr std::uint64_t kWorldStateMagic = 0x31444c524f574752ULL;   // "RGWORLD1"
}  // namespace

ShovelBody ShovelBody::from(const tool::MassProperties& mp) {
  ShovelBody b;
  b.mass = mp.mass;
  b.com_tool = mp.centroid;
  b.inertia_com = mp.inertia;
  return b;
}

struct RigidWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btSphereShape tractor_shape{0.01};   // collision shapes are required but never collide
  btSphereShape shovel_shape{0.01};
  std::unique_ptr<btRigidBody> tractor, shovel;
  std::unique_ptr<btFixedConstraint> joint;
  btJointFeedback feedback;
  // the sub-step being taken (read by the pre-tick callback)
  btTransform tractor_start;
  btVector3 tractor_mean_velocity{0, 0, 0};

  ~Impl() {
    if (joint) world.removeConstraint(joint.get());
    if (shovel) world.removeRigidBody(shovel.get());
    if (tractor) world.removeRigidBody(tractor.get());
  }
};

struct RigidWorldTick {
  // Runs inside stepSimulation after Bullet's kinematic update (saveKinematicState), before the
  // solver: the tractor at the sub-step's start pose with its mean velocity over the sub-step.
  static void pre_tick(btDynamicsWorld* w, btScalar) {
    auto* impl = static_cast<RigidWorld::Impl*>(w->getWorldUserInfo());
    impl->tractor->setWorldTransform(impl->tractor_start);
    impl->tractor->setInterpolationWorldTransform(impl->tractor_start);
    impl->tractor->setLinearVelocity(impl->tractor_mean_velocity);
    impl->tractor->setAngularVelocity(btVector3(0, 0, 0));
    impl->tractor->setInterpolationLinearVelocity(impl->tractor_mean_velocity);
    impl->tractor->setInterpolationAngularVelocity(btVector3(0, 0, 0));
  }
};

Pose RigidWorld::tractor_pose(double t) const {
  Pose p = Pose::Identity();
  p.translation() = mount0_ + Vec3::UnitX() * (p_.profile.position(t) - p_.profile.position(p_.start_time));
  return p;
}

RigidWorld::RigidWorld(const RigidWorldParams& p) : impl_(std::make_unique<Impl>()), p_(p), time_(p.start_time) {
  const ShovelBody& s = p.shovel;
  if (!(std::isfinite(s.mass) && s.mass > 0)) bad("shovel mass must be finite and > 0 kg");
  if (!s.com_tool.allFinite() || !s.inertia_com.allFinite()) bad("shovel centre of mass and inertia must be finite");
  if (!p.gravity.allFinite() || !p.mount_tool.allFinite()) bad("gravity and mount point must be finite");
  if (p.substeps < 1) bad("substeps must be >= 1");
  if (p.solver_iterations < 1) bad("solver_iterations must be >= 1");
  if (!(p.joint_erp > 0 && p.joint_erp <= 1)) bad("joint_erp must be in (0, 1]");
  if (!(p.joint_cfm >= 0)) bad("joint_cfm must be >= 0");
  // principal axes of the inertia (Bullet bodies have a diagonal inertia in their own frame)
  const Mat3 Isym = 0.5 * (s.inertia_com + s.inertia_com.transpose());
  Eigen::SelfAdjointEigenSolver<Mat3> es(Isym);
  if (es.info() != Eigen::Success || es.eigenvalues().minCoeff() <= 0) bad("shovel inertia must be positive definite");
  Mat3 Q = es.eigenvectors();
  if (Q.determinant() < 0) Q.col(2) = -Q.col(2);
  tool_body_ = Pose::Identity();
  tool_body_.linear() = Q;
  tool_body_.translation() = s.com_tool;
  const Vec3 I = es.eigenvalues();

  Impl& m = *impl_;
  m.world.setGravity(bt(p.gravity));
  m.world.getSolverInfo().m_numIterations = p.solver_iterations;
  m.world.setInternalTickCallback(&RigidWorldTick::pre_tick, impl_.get(), true);

  mount0_ = p.tool_pose * p.mount_tool;
  m.tractor_start = bt(tractor_pose(time_));
  {
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, &m.tractor_shape, btVector3(0, 0, 0));
    ci.m_startWorldTransform = m.tractor_start;
    m.tractor = std::make_unique<btRigidBody>(ci);
    m.tractor->setCollisionFlags(m.tractor->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                                 btCollisionObject::CF_NO_CONTACT_RESPONSE);
    m.tractor->setActivationState(DISABLE_DEACTIVATION);
    m.world.addRigidBody(m.tractor.get(), 1, 0);   // collides with nothing
  }
  const Pose body0 = p.tool_pose * tool_body_;
  {
    btRigidBody::btRigidBodyConstructionInfo ci(s.mass, nullptr, &m.shovel_shape, bt(I));
    ci.m_startWorldTransform = bt(body0);
    ci.m_linearDamping = 0;
    ci.m_angularDamping = 0;
    m.shovel = std::make_unique<btRigidBody>(ci);
    m.shovel->setCollisionFlags(m.shovel->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    m.shovel->setActivationState(DISABLE_DEACTIVATION);
    m.shovel->setSleepingThresholds(0, 0);
    m.world.addRigidBody(m.shovel.get(), 2, 0);
    m.shovel->setGravity(bt(p.gravity));
    m.shovel->setLinearVelocity(btVector3(p.profile.velocity(time_), 0, 0));
  }
  // joint frames: both at the mount point with world axes at the start
  Pose inA = Pose::Identity();
  Pose inB = body0.inverse() * Eigen::Translation3d(mount0_);
  m.joint = std::make_unique<btFixedConstraint>(*m.tractor, *m.shovel, bt(inA), bt(inB));
  for (int axis = 0; axis < 6; ++axis) {
    m.joint->setParam(BT_CONSTRAINT_STOP_ERP, p.joint_erp, axis);
    m.joint->setParam(BT_CONSTRAINT_STOP_CFM, p.joint_cfm, axis);
  }
  m.joint->setJointFeedback(&m.feedback);
  m.joint->enableFeedback(true);
  m.world.addConstraint(m.joint.get(), true);   // no collision between the linked bodies
}

RigidWorld::~RigidWorld() = default;

void RigidWorld::set_tool_load(const Vec3& force, const Vec3& torque_about_com) {
  if (!force.allFinite() || !torque_about_com.allFinite()) bad("tool load must be finite");
  load_f_ = force;
  load_t_ = torque_about_com;
}

void RigidWorld::step(double dt) {
  if (!(std::isfinite(dt) && dt > 0)) bad("step dt must be finite and > 0 s");
  Impl& m = *impl_;
  const double h = dt / p_.substeps;
  Vec3 fsum = Vec3::Zero(), tsum = Vec3::Zero();
  const double t0 = time_;
  for (int k = 0; k < p_.substeps; ++k) {
    const double ta = t0 + k * h, tb = (k + 1 == p_.substeps) ? t0 + dt : t0 + (k + 1) * h;
    m.tractor_start = bt(tractor_pose(ta));
    const double vmean = (p_.profile.position(tb) - p_.profile.position(ta)) / (tb - ta);
    m.tractor_mean_velocity = btVector3(vmean, 0, 0);
    m.tractor->setWorldTransform(m.tractor_start);
    m.tractor->setInterpolationWorldTransform(m.tractor_start);
    m.shovel->applyCentralForce(bt(load_f_));
    m.shovel->applyTorque(bt(load_t_));
    m.world.stepSimulation(tb - ta, 0);
    fsum += eig(m.feedback.m_appliedForceBodyB);
    tsum += eig(m.feedback.m_appliedTorqueBodyB);
  }
  time_ = t0 + dt;
  const btTransform end = bt(tractor_pose(time_));
  m.tractor->setWorldTransform(end);
  m.tractor->setInterpolationWorldTransform(end);
  m.tractor_start = end;
  sensor_f_ = fsum / p_.substeps;
  sensor_t_ = tsum / p_.substeps;
}

std::string RigidWorld::serialize_state() const {
  const Impl& m = *impl_;
  Out o;
  o.u(kWorldStateMagic);
  o.d(time_);
  o.v(load_f_);
  o.v(load_t_);
  o.v(sensor_f_);
  o.v(sensor_t_);
  for (const btRigidBody* b : {m.tractor.get(), m.shovel.get()}) {
    o.t(b->getWorldTransform());
    o.t(b->getInterpolationWorldTransform());
    o.v(b->getLinearVelocity());
    o.v(b->getAngularVelocity());
    o.v(b->getInterpolationLinearVelocity());
    o.v(b->getInterpolationAngularVelocity());
  }
  o.t(m.tractor_start);
  o.v(m.tractor_mean_velocity);
  o.u(static_cast<std::uint64_t>(m.solver.getRandSeed()));
  return o.b;
}

void RigidWorld::restore_state(const std::string& s) {
  Impl& m = *impl_;
  In in{s};
  if (in.get<std::uint64_t>() != kWorldStateMagic) throw std::runtime_error("rigid world state: not a rigid world state");
  time_ = in.d();
  load_f_ = in.ev();
  load_t_ = in.ev();
  sensor_f_ = in.ev();
  sensor_t_ = in.ev();
  for (btRigidBody* b : {m.tractor.get(), m.shovel.get()}) {
    const btTransform w = in.t(), wi = in.t();
    const btVector3 lv = in.bv(), av = in.bv(), ilv = in.bv(), iav = in.bv();
    // setCenterOfMassTransform() would overwrite the interpolation state: set each part itself
    b->setWorldTransform(w);
    b->setInterpolationWorldTransform(wi);
    b->setLinearVelocity(lv);
    b->setAngularVelocity(av);
    b->setInterpolationLinearVelocity(ilv);
    b->setInterpolationAngularVelocity(iav);
    b->updateInertiaTensor();   // the world inverse inertia from the transform, as after a step
  }
  m.tractor_start = in.t();
  m.tractor_mean_velocity = in.bv();
  m.solver.setRandSeed(static_cast<unsigned long>(in.get<std::uint64_t>()));
  if (in.pos != s.size()) throw std::runtime_error("rigid world state: trailing bytes");
}

Pose RigidWorld::tool_pose() const { return eig(impl_->shovel->getWorldTransform()) * tool_body_.inverse(); }
Vec3 RigidWorld::tool_com() const { return eig(impl_->shovel->getWorldTransform().getOrigin()); }
Vec3 RigidWorld::tool_velocity() const { return eig(impl_->shovel->getLinearVelocity()); }
Vec3 RigidWorld::tool_angular_velocity() const { return eig(impl_->shovel->getAngularVelocity()); }
Vec3 RigidWorld::tractor_position() const { return Vec3(tractor_pose(time_).translation()); }
Vec3 RigidWorld::tractor_velocity() const { return Vec3::UnitX() * p_.profile.velocity(time_); }
Vec3 RigidWorld::mount_position() const { return tool_pose() * p_.mount_tool; }
Vec3 RigidWorld::sensor_force() const { return sensor_f_; }
Vec3 RigidWorld::sensor_torque_com() const { return sensor_t_; }
Vec3 RigidWorld::sensor_moment() const { return sensor_t_ + (tool_com() - mount_position()).cross(sensor_f_); }

}  // namespace coupling
