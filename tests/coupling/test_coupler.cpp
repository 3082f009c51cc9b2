// DEM + tool contact + Bullet in one loop (coupling/coupler.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "coupling/coupler.hpp"
#include "tests/tool/test_meshes.hpp"

using coupling::Coupler;
using coupling::RigidWorld;
using coupling::RigidWorldParams;
using dem::Vec3;

namespace {

struct Scene {
  dem::Simulation sim;
  int soil = 0, steel = 0;
  explicit Scene(dem::RollingModel rm = dem::RollingModel::None) {
    dem::Material s{"soil", 2500, 0, 1.9e7, 0.3}, st{"steel", 7850, 0, 7.9e10, 0.3};
    soil = sim.materials.add_material(s);
    steel = sim.materials.add_material(st);
    dem::InteractionParams p;
    p.restitution = 0.35;
    p.static_friction = 0.5;
    p.rolling_friction = rm == dem::RollingModel::None ? 0.0 : 0.3;
    p.rolling_model = rm;
    sim.materials.set_interaction(soil, soil, p);
    sim.materials.set_interaction(soil, steel, p);
    sim.materials.set_interaction(steel, steel, p);
    sim.params.dt = 1e-5;
  }
};

}  // namespace

TEST_CASE("coupling_coupler_sensor_carries_particle_weight_and_moment", "[coupling]") {
  // A steel slab held by a still tractor, a soil sphere resting on it off-centre: after the
  // bounce has died out the sensor carries the sphere's weight and its moment about the mount.
  Scene sc;
  tool::TriangleMesh mesh = tool_test::box(Vec3(-0.1, -0.1, -0.02), Vec3(0.1, 0.1, 0));
  const tool::MeshReport rep = tool::validate_mesh(mesh, "slab", 7850.0);
  REQUIRE(rep.solid.has_value());
  const double r = 0.01;
  sc.sim.particles.add(1, r, 2500, sc.soil, Vec3(0.05, 0, r + 1e-4));
  tool::ToolContact tc(mesh, sc.steel);
  RigidWorldParams p;
  p.shovel = coupling::ShovelBody::from(*rep.solid);
  p.mount_tool = Vec3(0, 0, 0.2);
  RigidWorld world(p);
  Coupler cp(sc.sim, tc, world);
  cp.run(20000);
  const double W = sc.sim.particles.mass[0] * 9.81;
  const Vec3 S = world.sensor_force(), M = world.sensor_moment();
  const Vec3 M_expect(0, -0.05 * W, 0);   // -(p - mount) x (0, 0, -W) with p - mount = (0.05, 0, -0.2)
  const double pose_err = (tc.pose().matrix() - world.tool_pose().matrix()).norm();
  std::printf("coupler: weight %.6g N, sensor (%.6g %.6g %.6g) N, moment (%.6g %.6g %.6g) N m (expect %.6g), "
              "tool moved %.3g m\n",
              W, S.x(), S.y(), S.z(), M.x(), M.y(), M.z(), M_expect.y(),
              (world.mount_position() - world.tractor_position()).norm());
  CHECK(tc.load().contacts == 1);
  CHECK(S.z() == Approx(W).epsilon(1e-3));
  CHECK(std::abs(S.x()) < 1e-3 * W);
  CHECK((M - M_expect).norm() < 1e-3 * std::abs(M_expect.y()));
  CHECK(pose_err < 1e-12);
  CHECK(std::abs(world.time() - sc.sim.time) < 1e-12);
}

TEST_CASE("coupling_coupler_tool_moves_with_tractor", "[coupling]") {
  // The tractor drives the slab at 0.5 m/s under a sphere: the tool pose seen by the DEM follows
  // the tractor, friction drags the sphere forwards, and at field speed (no acceleration of the
  // shovel) the sensor reads minus the load the DEM applied: a positive draft while the sphere
  // slides.
  Scene sc(dem::RollingModel::ElasticPlastic);
  tool::TriangleMesh mesh = tool_test::box(Vec3(-0.3, -0.1, -0.02), Vec3(0.3, 0.1, 0));
  const tool::MeshReport rep = tool::validate_mesh(mesh, "slab", 7850.0);
  const double r = 0.01;
  sc.sim.particles.add(1, r, 2500, sc.soil, Vec3(0, 0, r - 1e-5));
  tool::ToolContact tc(mesh, sc.steel);
  RigidWorldParams p;
  p.shovel = coupling::ShovelBody::from(*rep.solid);
  p.mount_tool = Vec3(0, 0, 0.2);
  p.profile = coupling::SpeedProfile(coupling::SpeedProfileParams{0.5, 0.01, 1.0, 0.01, 0.0});
  RigidWorld world(p);
  Coupler cp(sc.sim, tc, world);
  while (p.profile.phase(world.time() + sc.sim.params.dt) == coupling::SpeedProfile::Phase::Accelerate) cp.step();
  double max_mismatch = 0, max_load = 0, first_draft = 0;
  // the step that straddles the end of the acceleration, then the joint's transient: the
  // position error left by the acceleration (a h^2 / ERP) decays by (1 - ERP) per step
  for (int k = 0; k < 12; ++k) cp.step();
  for (int k = 0; k < 2000; ++k) {
    const Vec3 applied = tc.load().force;
    cp.step();
    if (k == 0) first_draft = world.sensor_force().x();
    max_mismatch = std::max(max_mismatch, (world.sensor_force() + applied).norm());
    max_load = std::max(max_load, applied.norm());
  }
  const double tool_x = tc.pose().translation().x();
  const double weight = p.shovel.mass * 9.81;
  std::printf("coupler moving: tool at x %.6g m (tractor travelled %.6g m), sphere v %.4g m/s, draft at field "
              "speed %.4g N, max |sensor + applied load| %.3g N (max load %.3g N), motion rebuilds %lld\n",
              tool_x, p.profile.position(world.time()), sc.sim.particles.v[0].x(), first_draft, max_mismatch, max_load,
              tc.motion_builds());
  CHECK(tool_x == Approx(p.profile.position(world.time())).margin(1e-9));
  CHECK(sc.sim.particles.v[0].x() > 0.1);   // dragged along
  CHECK(first_draft > 0.5 * 0.5 * sc.sim.particles.mass[0] * 9.81);   // sliding friction resists: draft > 0
  CHECK(max_mismatch < 1e-6 * weight);
  CHECK(tc.motion_builds() > 0);
}
