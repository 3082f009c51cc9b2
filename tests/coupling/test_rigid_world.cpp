// Bullet world, tractor motion and load sensor (coupling/rigid_world.hpp, speed_profile.hpp).
#include <btBulletDynamicsCommon.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "coupling/rigid_world.hpp"
#include "tool/shovel.hpp"

using coupling::RigidWorld;
using coupling::RigidWorldParams;
using coupling::SpeedProfile;
using coupling::SpeedProfileParams;
using dem::Vec3;

static_assert(sizeof(btScalar) == 8, "tests must see the double-precision Bullet build");

namespace {

coupling::ShovelBody shovel_body() {
  tool::TriangleMesh m = tool::make_shovel();
  const tool::MeshReport rep = tool::validate_mesh(m, "shovel", 7850.0);
  REQUIRE(rep.solid.has_value());
  return coupling::ShovelBody::from(*rep.solid);
}

RigidWorldParams base_params() {
  RigidWorldParams p;
  p.shovel = shovel_body();
  p.mount_tool = Vec3(-0.09, 0, 0.25);   // top of the shank
  p.tool_pose = coupling::Pose::Identity();
  p.tool_pose.translation() = Vec3(0.5, 0, 0);
  return p;
}

double rel(const Vec3& a, const Vec3& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

}  // namespace

TEST_CASE("coupling_bullet_is_double_precision", "[coupling]") {
  CHECK(sizeof(btScalar) == 8);
  btVector3 v(1.0, 0, 0);
  v += btVector3(1e-12, 0, 0);
  CHECK(v.x() - 1.0 > 0.9e-12);   // a float build would lose this
}

TEST_CASE("coupling_speed_profile_continuous_and_reaches_field_speed", "[coupling]") {
  const SpeedProfile sp = SpeedProfile::scaled_to_bin(4.0, 1.2, 0.1, 0.7, 0.05, 0.3);
  CHECK(sp.params().accel_distance == Approx(0.4));
  CHECK(sp.params().hold_distance == Approx(2.8));
  CHECK(sp.params().decel_distance == Approx(0.2));
  const double eps = 1e-12;
  double jump_x = 0, jump_v = 0;
  for (double t : {sp.params().start_time, sp.accel_end(), sp.hold_end(), sp.end_time()}) {
    jump_x = std::max(jump_x, std::abs(sp.position(t + eps) - sp.position(t - eps)));
    jump_v = std::max(jump_v, std::abs(sp.velocity(t + eps) - sp.velocity(t - eps)));
  }
  std::printf("speed profile: jumps at zone ends x %.3g m v %.3g m/s; accel %.4g decel %.4g m/s^2, end %.5g s\n",
              jump_x, jump_v, sp.acceleration_magnitude(), sp.deceleration_magnitude(), sp.end_time());
  CHECK(jump_x < 1e-10);
  CHECK(jump_v < 1e-10);
  CHECK(sp.velocity(0.5 * (sp.accel_end() + sp.hold_end())) == 1.2);
  CHECK(sp.position(sp.accel_end()) == Approx(0.4).epsilon(1e-12));
  CHECK(sp.position(sp.hold_end()) == Approx(3.2).epsilon(1e-12));
  CHECK(sp.position(sp.end_time() + 1) == Approx(3.4).epsilon(1e-12));
  CHECK(sp.velocity(0.0) == 0.0);
  CHECK(sp.velocity(sp.end_time() + 1) == 0.0);
  // position is the integral of velocity (trapezoid rule over the whole motion)
  const int n = 200000;
  const double T = sp.end_time() + 0.1, h = T / n;
  double x = 0;
  for (int k = 0; k < n; ++k) x += 0.5 * h * (sp.velocity(k * h) + sp.velocity((k + 1) * h));
  CHECK(x == Approx(sp.position(T)).epsilon(1e-6));
  CHECK_THROWS_AS(SpeedProfile(SpeedProfileParams{1.0, 0.0, 1.0, 0.1, 0}), std::invalid_argument);
}

TEST_CASE("coupling_sensor_reads_constant_load_with_tractor_at_rest", "[coupling]") {
  RigidWorldParams p = base_params();
  RigidWorld w(p);
  const double m = w.shovel().mass;
  const Vec3 F(-350.0, 40.0, 120.0);
  w.set_tool_load(F, Vec3::Zero());
  for (int k = 0; k < 300; ++k) w.step(1e-5);
  const Vec3 Sf = w.sensor_force();
  const Vec3 com = w.tool_com(), mount = w.mount_position();
  const Vec3 M_expect = -(com - mount).cross(F);   // the joint balances F's moment about the mount
  const double drift = (w.mount_position() - w.tractor_position()).norm();
  std::printf("held load: shovel %.4g kg, sensor (%.9g %.9g %.9g) N, rel err %.3g; moment rel err %.3g; "
              "mount drift %.3g m\n",
              m, Sf.x(), Sf.y(), Sf.z(), rel(Sf, -F), rel(w.sensor_moment(), M_expect), drift);
  CHECK(rel(Sf, -F) < 1e-6);
  CHECK(rel(w.sensor_moment(), M_expect) < 1e-6);
  CHECK(drift < 1e-6);
  // draft convention: the soil pushes back (-x), the sensor reads the draft as +x
  CHECK(Sf.x() == Approx(350.0).epsilon(1e-6));

  // a pure moment about the centre of mass
  RigidWorld w2(p);
  const Vec3 M(12.0, -25.0, 6.0);
  w2.set_tool_load(Vec3::Zero(), M);
  for (int k = 0; k < 300; ++k) w2.step(1e-5);
  std::printf("held moment: torque rel err %.3g, moment@mount rel err %.3g, |force| %.3g N\n",
              rel(w2.sensor_torque_com(), -M), rel(w2.sensor_moment(), -M), w2.sensor_force().norm());
  CHECK(rel(w2.sensor_torque_com(), -M) < 1e-6);
  CHECK(rel(w2.sensor_moment(), -M) < 1e-6);
  CHECK(w2.sensor_force().norm() < 1e-6 * M.norm());
}

TEST_CASE("coupling_shovel_follows_tractor_at_constant_speed", "[coupling]") {
  for (int sub : {1, 4}) {
    RigidWorldParams p = base_params();
    p.substeps = sub;
    p.profile = SpeedProfile(SpeedProfileParams{1.5, 0.2, 20.0, 0.2, -1.0});   // holding 1.5 m/s from t = -0.73 s
    RigidWorld w(p);
    double err = 0, fmax = 0;
    Vec3 fmean = Vec3::Zero();
    for (int k = 0; k < 3000; ++k) {
      w.step(1e-5);
      err = std::max(err, (w.mount_position() - w.tractor_position()).norm());
      fmax = std::max(fmax, w.sensor_force().norm());
      fmean += w.sensor_force() / 3000.0;
    }
    const double weight = w.shovel().mass * 9.81;
    std::printf("constant speed (%d substeps): travelled %.6g m, max position error %.3g m, max |sensor| %.3g N "
                "(%.3g of the shovel's weight), |mean sensor| %.3g N, v %.12g m/s\n",
                sub, w.tractor_position().x() - 0.41, err, fmax, fmax / weight, fmean.norm(), w.tool_velocity().x());
    CHECK(w.tractor_position().x() - 0.41 == Approx(1.5 * 0.03).epsilon(1e-9));
    CHECK(err < 1e-6);
    // m a = 0: what remains is round-off in the joint's position error (ERP x ulp(x) / dt^2)
    CHECK(fmax < 2e-6 * weight);
    CHECK(fmean.norm() < 1e-6 * weight);
    CHECK(w.tool_velocity().x() == Approx(1.5).epsilon(1e-9));
  }
}

TEST_CASE("coupling_sensor_reads_mass_times_acceleration", "[coupling]") {
  for (bool gravity : {false, true}) {
    RigidWorldParams p = base_params();
    p.gravity = gravity ? Vec3(0, 0, -9.81) : Vec3::Zero();
    p.profile = SpeedProfile(SpeedProfileParams{1.0, 0.05, 1.0, 0.05, 0.0});   // a = 10 m/s^2 for 0.1 s
    RigidWorld w(p);
    const double m = w.shovel().mass, a = p.profile.acceleration_magnitude();
    double err = 0;
    for (int k = 0; k < 1000; ++k) {
      w.step(5e-5);
      err = std::max(err, (w.mount_position() - w.tractor_position()).norm());
    }
    CHECK(p.profile.phase(w.time()) == SpeedProfile::Phase::Accelerate);
    const Vec3 expect = m * (Vec3(a, 0, 0) - p.gravity);
    const Vec3 Mexp = (w.tool_com() - w.mount_position()).cross(expect);   // about the mount, no spin-up
    std::printf("acceleration (gravity %s): sensor (%.8g %.8g %.8g) N, expected m(a-g) = (%.8g %.8g %.8g) N, "
                "rel err %.3g, moment rel err %.3g, max position error %.3g m\n",
                gravity ? "on" : "off", w.sensor_force().x(), w.sensor_force().y(), w.sensor_force().z(), expect.x(),
                expect.y(), expect.z(), rel(w.sensor_force(), expect), rel(w.sensor_moment(), Mexp), err);
    CHECK(rel(w.sensor_force(), expect) < 0.01);
    // the joint also carries the moment of m(a - g) about the mount
    CHECK(rel(w.sensor_moment(), Mexp) < 0.01);
    CHECK(err < 1e-6);
  }
}
