// Particle–tool contact force provider (tool/tool_contact.hpp).
#include "test_meshes.hpp"
#include "tool/shovel.hpp"
#include "tool/tool_contact.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

using tool::FeatureType;
using tool::Pose;
using tool::ToolContact;
using tool::TriangleMesh;
using tool::Vec3;

namespace {

struct Mats {
  int soil, steel;
};

// Soil and steel (DESIGN.md §5), with the soil–steel interaction given.
Mats add_materials(dem::Simulation& s, const dem::InteractionParams& soil_steel) {
  dem::Material soil;
  soil.name = "soil";
  soil.density = 2500;
  soil.shear_modulus = 1.9e7;
  soil.poisson = 0.3;
  dem::Material steel;
  steel.name = "steel";
  steel.density = 7850;
  steel.shear_modulus = 7.9e10;
  steel.poisson = 0.3;
  Mats m;
  m.soil = s.materials.add_material(soil);
  m.steel = s.materials.add_material(steel);
  dem::InteractionParams ss;
  ss.restitution = 0.5;
  ss.static_friction = 0.6;
  ss.rolling_model = dem::RollingModel::None;
  s.materials.set_interaction(m.soil, m.soil, ss);
  s.materials.set_interaction(m.soil, m.steel, soil_steel);
  s.materials.set_interaction(m.steel, m.steel, ss);
  return m;
}

dem::InteractionParams soil_steel_law(double e = 0.35, double mu = 0.5, double mu_r = 0.3,
                                      dem::RollingModel rm = dem::RollingModel::ConstantTorque) {
  dem::InteractionParams p;
  p.restitution = e;
  p.static_friction = mu;
  p.rolling_friction = mu_r;
  p.rolling_model = rm;
  return p;
}

// A large square in z = 0 as two triangles sharing the diagonal (-L,-L)–(L,L).
TriangleMesh flat_square(double L) {
  TriangleMesh m;
  m.vertices = {Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

struct PlaneCompare {
  double max_x = 0, max_v = 0, max_w = 0, max_f = 0, peak_force = 0;
  int steps_touching = 0;
  bool saw_edge = false, saw_face = false;
};

// The same sphere dropped on a dem plane wall and on a two-triangle mesh in the same place.
PlaneCompare compare_plane(const Vec3& x0, const Vec3& v0, const Vec3& w0, const dem::InteractionParams& law,
                           int steps) {
  dem::Simulation a, b;
  for (dem::Simulation* s : {&a, &b}) {
    s->params.dt = 2e-6;
    s->params.skin = 0.001;
  }
  const Mats ma = add_materials(a, law);
  const Mats mb = add_materials(b, law);
  const double r = 0.005;
  a.particles.add(1, r, 2500, ma.soil, x0, v0, w0, 0);
  b.particles.add(1, r, 2500, mb.soil, x0, v0, w0, 0);
  dem::Wall w;
  w.name = "floor";
  w.type = dem::WallType::Plane;
  w.point = Vec3::Zero();
  w.normal = Vec3::UnitZ();
  w.material = ma.steel;
  a.walls.push_back(w);
  ToolContact tc(flat_square(1.0), mb.steel);
  tc.attach(b);
  a.initialize();
  b.initialize();
  // differences relative to each quantity's peak magnitude over the run
  PlaneCompare out;
  double px = 0, pv = 0, pw = 0;
  for (int k = 0; k < steps; ++k) {
    a.step();
    b.step();
    px = std::max(px, a.particles.x[0].norm());
    pv = std::max(pv, a.particles.v[0].norm());
    pw = std::max(pw, a.particles.w[0].norm());
    out.max_x = std::max(out.max_x, (a.particles.x[0] - b.particles.x[0]).norm());
    out.max_v = std::max(out.max_v, (a.particles.v[0] - b.particles.v[0]).norm());
    out.max_w = std::max(out.max_w, (a.particles.w[0] - b.particles.w[0]).norm());
    const Vec3 fa = a.wall_force(0), fb = tc.load().force;
    out.peak_force = std::max(out.peak_force, fa.norm());
    out.max_f = std::max(out.max_f, (fa - fb).norm());
    if (tc.load().contacts > 0) ++out.steps_touching;
    for (const auto& c : tc.contact_states()) {
      if (c.feature.type == FeatureType::Edge) out.saw_edge = true;
      if (c.feature.type == FeatureType::Face) out.saw_face = true;
    }
  }
  out.max_x /= px;
  out.max_v /= pv;
  out.max_w /= pw;
  out.max_f /= std::max(out.peak_force, 1e-30);
  return out;
}

}  // namespace

TEST_CASE("tool_contact_flat_mesh_matches_plane_wall", "[tool][tool_contact]") {
  // Oblique impact with spin and friction: bounce, slide, roll to rest. With elastic–plastic
  // rolling resistance over the whole 0.12 s; with the constant-torque (CDT) model over the
  // impact and sliding phase only: once the sphere nearly stops, CDT's torque flips sign with the
  // sign of a vanishing spin and round-off differences grow (a property of CDT, the same for a
  // plane wall started 1e-15 away), so a longer comparison would test that, not the mesh.
  struct Case {
    dem::RollingModel rm;
    int steps;
    const char* name;
  };
  for (const Case& k : {Case{dem::RollingModel::ElasticPlastic, 60000, "epsd"},
                        Case{dem::RollingModel::ConstantTorque, 20000, "cdt"}}) {
    const auto law = soil_steel_law(0.35, 0.5, 0.3, k.rm);
    const PlaneCompare c = compare_plane(Vec3(0.3, -0.2, 0.0052), Vec3(0.4, 0.15, -0.5), Vec3(20, -10, 5), law, k.steps);
    std::printf("flat mesh vs plane (face, %s, %d steps): max rel diff x %.3g v %.3g w %.3g force %.3g "
                "(peak %.4g N, %d steps touching)\n",
                k.name, k.steps, c.max_x, c.max_v, c.max_w, c.max_f, c.peak_force, c.steps_touching);
    CHECK(c.steps_touching > 500);
    CHECK(c.saw_face);
    CHECK(c.max_x < 1e-9);
    CHECK(c.max_v < 1e-9);
    CHECK(c.max_w < 1e-9);
    CHECK(c.max_f < 1e-9);
  }
}

TEST_CASE("tool_contact_flat_mesh_matches_plane_wall_on_shared_edge", "[tool][tool_contact]") {
  // Centre on the shared diagonal, moving along it (spin about the perpendicular keeps it there):
  // the contact is the one Edge contact of the coplanar triangles, never two.
  const auto law = soil_steel_law(0.35, 0.5, 0.3, dem::RollingModel::ElasticPlastic);
  const PlaneCompare c = compare_plane(Vec3(0.1, 0.1, 0.0052), Vec3(0.3, 0.3, -0.5), Vec3(30, -30, 0), law, 60000);
  std::printf("flat mesh vs plane (diagonal edge): max rel diff x %.3g v %.3g w %.3g force %.3g (peak %.4g N)\n",
              c.max_x, c.max_v, c.max_w, c.max_f, c.peak_force);
  CHECK(c.steps_touching > 5000);
  CHECK(c.saw_edge);
  CHECK(c.max_x < 1e-9);
  CHECK(c.max_v < 1e-9);
  CHECK(c.max_w < 1e-9);
  CHECK(c.max_f < 1e-9);
}

TEST_CASE("tool_contact_no_force_jump_across_convex_edge", "[tool][tool_contact]") {
  // Box x in [-0.1, 0], z in [-0.1, 0] (tool frame), moving in -x under a still sphere whose
  // centre stays at height h over the top face: the contact goes top face -> convex edge ->
  // ends. Elastic (e = 1) with friction at the Coulomb cap.
  dem::Simulation s;
  s.params.dt = 1e-5;
  s.params.gravity.setZero();
  const double mu = 0.5;
  const Mats m = add_materials(s, soil_steel_law(1.0, mu, 0.0, dem::RollingModel::None));
  const double r = 0.01, h = 0.008, d0 = r - h, V = 1.0;
  s.particles.add(1, r, 2500, m.soil, Vec3(0, 0, h));
  ToolContact tc(tool_test::box(Vec3(-0.1, -0.1, -0.1), Vec3(0, 0.1, 0)), m.steel);
  auto place = [&](double t) {
    Pose p = Pose::Identity();
    p.translation() = Vec3(0.01 - V * t, 0, 0);   // sphere at tool-frame x = -0.01 + V t
    tc.set_pose(p);
    tc.set_velocity(Vec3(-V, 0, 0), Vec3::Zero());
  };
  place(0);
  tc.attach(s);
  s.initialize();
  const auto& L = s.materials.law(m.soil, m.steel);
  const double Fn0 = 4.0 / 3.0 * L.E_star * std::sqrt(r * d0) * d0;
  const double St = 8 * L.G_star * std::sqrt(r * d0);
  const double dx = V * s.params.dt;
  // |dF| <= (1+mu) (dFn/dx + Fn |dtheta/dx|) dx + S_t dx, with dFn/dx <= 2 E* sqrt(R d0), |dtheta/dx| <= 1/h
  const double bound = ((1 + mu) * (2 * L.E_star * std::sqrt(r * d0) + Fn0 / h) + St) * dx;
  Vec3 prev = Vec3::Zero();
  double max_jump = 0, max_force = 0;
  int handovers = 0, max_contacts = 0;
  FeatureType last = FeatureType::Face;
  bool capped_after_handover = false;
  const int steps = 2000;
  for (int k = 1; k <= steps; ++k) {
    place(k * s.params.dt);
    s.particles.f[0].setZero();
    s.particles.t[0].setZero();
    tc.compute(s);
    const Vec3 F = tc.load().force;
    if (k > 1) max_jump = std::max(max_jump, (F - prev).norm());
    prev = F;
    max_force = std::max(max_force, F.norm());
    max_contacts = std::max(max_contacts, static_cast<int>(tc.load().contacts));
    const auto st = tc.contact_states();
    if (!st.empty()) {
      if (st[0].feature.type != last) {
        ++handovers;
        last = st[0].feature.type;
        const double fn = (tc.load().normal_elastic + tc.load().normal_damping).norm();
        capped_after_handover = tc.load().tangential.norm() > 0.99 * mu * fn;
      }
    }
  }
  std::printf("convex edge: max step change %.4g N (bound %.4g N, Fn0 %.4g N, mu Fn0 %.4g N), %d handover(s), "
              "%lld motion rebuilds\n",
              max_jump, bound, Fn0, mu * Fn0, handovers, tc.motion_builds());
  CHECK(max_force > 0.9 * Fn0);
  CHECK(max_contacts == 1);
  CHECK(handovers >= 1);
  CHECK(capped_after_handover);          // friction history carried over the edge
  CHECK(max_jump < bound);
  CHECK(tc.load().contacts == 0);        // passed the edge: contact ended
  CHECK(tc.contact_states().empty());    // and its history was dropped
  CHECK(tc.motion_builds() > 0);         // candidates followed the moving tool
}

namespace {

struct SlopeRun {
  std::map<dem::Id, std::array<Vec3, 3>> state;
  std::vector<Vec3> tool_force;
  long long rebuilds = 0, permutations = 0;
  double max_shear = 0;
};

// Spheres far apart (no particle–particle contacts) on a tilted two-triangle plane, thrown
// along it: they slide, stick and roll with elastic–plastic rolling resistance.
SlopeRun run_slope(bool resort) {
  dem::Simulation s;
  s.params.dt = 1e-5;
  s.params.skin = resort ? 2e-4 : 0.02;
  s.params.sort_every_rebuilds = resort ? 1 : 0;
  const Mats m = add_materials(s, soil_steel_law(0.35, 0.5, 0.2, dem::RollingModel::ElasticPlastic));
  const double tilt = 20.0 * M_PI / 180.0;
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
  const Vec3 nrm = pose.linear() * Vec3::UnitZ();
  const Vec3 ex = pose.linear() * Vec3::UnitX(), ey = pose.linear() * Vec3::UnitY();
  const double r = 0.005;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int id = 0;
  // added in reverse raster order so that the first Morton re-sort permutes them
  for (int i = 7; i >= 0; --i)
    for (int j = 7; j >= 0; --j) {
      const Vec3 x = (i - 3.5) * 0.06 * ex + (j - 3.5) * 0.06 * ey + (r - 1e-5) * nrm;
      const Vec3 v = 0.15 * (u(rng) * ex + u(rng) * ey);
      s.particles.add(++id, r, 2500, m.soil, x, v, Vec3(u(rng), u(rng), u(rng)) * 10.0, 0);
    }
  ToolContact tc(flat_square(0.5), m.steel);
  tc.set_pose(pose);
  tc.attach(s);
  SlopeRun out;
  s.add_rebuild_listener([&](dem::Simulation&, const std::vector<dem::Index>& no) {
    ++out.rebuilds;
    if (!no.empty()) ++out.permutations;
  });
  s.initialize();
  for (int k = 0; k < 8000; ++k) {
    if (resort && k % 7 == 3) s.invalidate_lists();
    s.step();
    out.tool_force.push_back(tc.load().force);
    for (const auto& c : tc.contact_states())
      out.max_shear = std::max(out.max_shear, tc.history().value<Vec3>(c.record, "shear").norm());
  }
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    out.state[s.particles.id[i]] = {s.particles.x[i], s.particles.v[i], s.particles.w[i]};
  return out;
}

}  // namespace

TEST_CASE("tool_contact_history_survives_rebuilds_and_resorts", "[tool][tool_contact]") {
  const SlopeRun a = run_slope(false), b = run_slope(true);
  double dmax = 0, fmax = 0, fpeak = 0;
  for (const auto& [id, st] : a.state) {
    const auto& sb = b.state.at(id);
    for (int q = 0; q < 3; ++q) dmax = std::max(dmax, (st[q] - sb[q]).cwiseAbs().maxCoeff());
  }
  for (std::size_t k = 0; k < a.tool_force.size(); ++k) {
    fmax = std::max(fmax, (a.tool_force[k] - b.tool_force[k]).norm());
    fpeak = std::max(fpeak, a.tool_force[k].norm());
  }
  std::printf("history: rebuilds %lld vs %lld (re-sorts that permuted: %lld), max state diff %.3g, "
              "max tool force diff %.3g N of %.4g N, max spring %.3g m\n",
              a.rebuilds, b.rebuilds, b.permutations, dmax, fmax, fpeak, a.max_shear);
  CHECK(b.rebuilds > 1000);
  CHECK(b.permutations >= 1);
  CHECK(a.rebuilds < 20);
  CHECK(a.max_shear > 1e-7);   // the springs carried load
  CHECK(dmax == 0.0);          // per-particle arithmetic is order independent: bit for bit
  CHECK(fmax <= 1e-12 * fpeak);   // the tool sum is reduced in particle order: round-off only
}

TEST_CASE("tool_contact_moving_tool_damping_and_friction_signs", "[tool][tool_contact]") {
  // A still sphere resting with a small overlap on a flat mesh; the tool moves, or the sphere
  // moves with the opposite velocity: the contact must see the same relative velocity.
  auto run = [](const Vec3& v_tool, const Vec3& w_tool, const Vec3& ref, const Vec3& v_part, const Vec3& x_part) {
    dem::Simulation s;
    s.params.dt = 1e-6;
    s.params.gravity.setZero();
    const Mats m = add_materials(s, soil_steel_law(0.35, 0.5, 0.0, dem::RollingModel::None));
    s.particles.add(1, 0.005, 2500, m.soil, x_part, v_part);
    ToolContact tc(flat_square(1.0), m.steel);
    tc.set_reference_point(ref);
    tc.set_velocity(v_tool, w_tool);
    tc.attach(s);
    s.initialize();
    s.particles.f[0].setZero();
    tc.compute(s);
    return std::make_pair(tc.load(), Vec3(s.particles.f[0]));
  };
  const Vec3 x(0.5, 0, 0.005 - 2e-5);
  const double u = 0.2;
  // tool moving up into the particle: repulsive normal damping
  const auto [up, f_up] = run(Vec3(0, 0, u), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), x);
  CHECK(up.normal_damping.z() < 0);            // on the tool: pushed back down
  CHECK(f_up.z() > -up.normal_elastic.z());    // particle gets more than the elastic force
  // particle moving down instead: identical
  const auto [dn, f_dn] = run(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3(0, 0, -u), x);
  CHECK((up.force - dn.force).norm() <= 1e-12 * up.force.norm());
  // tool moving away: damping reduces the repulsion
  const auto [away, f_away] = run(Vec3(0, 0, -u), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), x);
  CHECK(away.normal_damping.z() > 0);
  // tool sliding in +x under the particle: friction drags the particle along +x
  const auto [sl, f_sl] = run(Vec3(u, 0, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), x);
  CHECK(f_sl.x() > 0);
  CHECK(sl.tangential.x() < 0);
  // tool spinning about z through the origin: surface velocity at the contact w x p = (0, 0.5 w, 0)
  const double w = 0.4;
  const auto [sp, f_sp] = run(Vec3::Zero(), Vec3(0, 0, w), Vec3::Zero(), Vec3::Zero(), x);
  const auto [tr, f_tr] = run(Vec3(0, 0.5 * w, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), x);
  std::printf("moving tool: damping on tool %.4g N (approach) / %.4g N (separation); spin vs translation "
              "tangential %.6g / %.6g N\n",
              up.normal_damping.z(), away.normal_damping.z(), sp.tangential.y(), tr.tangential.y());
  CHECK(f_sp.y() > 0);
  CHECK((sp.force - tr.force).norm() <= 1e-9 * sp.force.norm());
  // same spin about a reference point on the contact's vertical: no surface velocity there
  const auto [sp0, f_sp0] = run(Vec3::Zero(), Vec3(0, 0, w), Vec3(0.5, 0, 0.2), Vec3::Zero(), x);
  CHECK(sp0.tangential.norm() < 1e-9 * sp.tangential.norm());
}

TEST_CASE("tool_contact_reaction_is_minus_particle_forces", "[tool][tool_contact]") {
  // Many particles around a posed, moving, spinning shovel, with adhesion and elastic–plastic
  // rolling: the tool gets exactly minus the particles' force and moment (about the reference).
  dem::Simulation s;
  s.params.dt = 1e-6;
  s.params.gravity.setZero();
  auto law = soil_steel_law(0.35, 0.5, 0.3, dem::RollingModel::ElasticPlastic);
  law.surface_energy = 2.0;
  const Mats m = add_materials(s, law);
  const TriangleMesh mesh = tool::make_shovel();
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Vec3(0.2, 1, 0.4).normalized()).toRotationMatrix();
  pose.translation() = Vec3(1.0, 0.3, -0.1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const double r = 0.004;
  int id = 0;
  for (int k = 0; k < 600; ++k) {
    const int t = static_cast<int>(u(rng) * mesh.size());
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Vec3 p = mesh.corner(t, 0) + a * (mesh.corner(t, 1) - mesh.corner(t, 0)) + b * (mesh.corner(t, 2) - mesh.corner(t, 0));
    const Vec3 q = p + mesh.unit_normal(t) * r * (0.7 + 0.5 * u(rng));
    const Vec3 v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5), w = 50.0 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    s.particles.add(++id, r, 2500, m.soil, pose * q, v, w, static_cast<int>(u(rng) * 3));
  }
  ToolContact tc(mesh, m.steel);
  tc.set_pose(pose);
  tc.set_reference_point(Vec3(-0.05, 0, -0.1));
  tc.set_velocity(Vec3(1.0, 0.1, -0.2), Vec3(0.5, -1.0, 0.3));
  tc.attach(s);
  s.initialize();
  for (int rep = 0; rep < 3; ++rep) {   // a few steps so that springs and flags carry state
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      s.particles.f[i].setZero();
      s.particles.t[i].setZero();
    }
    tc.compute(s);
  }
  const Vec3 xref = tc.reference_point_world();
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    F += s.particles.f[i];
    M += (s.particles.x[i] - xref).cross(s.particles.f[i]) + s.particles.t[i];
  }
  const auto& L = tc.load();
  Vec3 Fl = Vec3::Zero(), Ml = Vec3::Zero();
  std::size_t cl = 0;
  for (const auto& l : tc.layer_loads()) {
    Fl += l.force;
    Ml += l.moment;
    cl += l.contacts;
  }
  std::printf("newton 3: %zu contacts on %zu particles (%zu near, %zu tunnelled), |F| %.4g N |M| %.4g N m, "
              "|F+sum f| %.3g, |M+sum| %.3g, %zu layers\n",
              L.contacts, L.particles_touching, L.particles_near, L.tunnelled, L.force.norm(), L.moment.norm(),
              (L.force + F).norm(), (L.moment + M).norm(), tc.layer_loads().size());
  CHECK(L.contacts > 300);
  CHECK((L.force + F).norm() <= 1e-12 * L.force.norm());
  CHECK((L.moment + M).norm() <= 1e-12 * L.moment.norm());
  CHECK((L.normal_elastic + L.normal_damping + L.tangential - L.force).norm() <= 1e-12 * L.force.norm());
  CHECK(tc.layer_loads().size() == 3);
  CHECK(cl == L.contacts);
  CHECK((Fl - L.force).norm() <= 1e-12 * L.force.norm());
  CHECK((Ml - L.moment).norm() <= 1e-12 * L.moment.norm());
  CHECK(L.normal_damping.norm() > 0);
  CHECK(L.tangential.norm() > 0);
}

TEST_CASE("tool_contact_bench_20k_near_shovel", "[.][bench][tool_contact]") {
  // Not run by default: cost per step of the tool contact for ~20k particles near the shovel.
  for (int threads : {1, 2}) {
    dem::Simulation s;
    s.params.dt = 1e-6;
    s.params.gravity.setZero();
    s.params.threads = threads;
    s.params.skin = 0.001;
    const Mats m = add_materials(s, soil_steel_law());
    const TriangleMesh mesh = tool::make_shovel();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    const double r = 0.0025;
    for (int k = 0; k < 20000; ++k) {
      const int t = static_cast<int>(u(rng) * mesh.size());
      double a = u(rng), b = u(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      const Vec3 p = mesh.corner(t, 0) + a * (mesh.corner(t, 1) - mesh.corner(t, 0)) + b * (mesh.corner(t, 2) - mesh.corner(t, 0));
      s.particles.add(k + 1, r, 2500, m.soil, p + mesh.unit_normal(t) * r * (0.8 + 0.6 * u(rng)));
    }
    ToolContact tc(mesh, m.steel);
    tc.set_velocity(Vec3(1, 0, 0), Vec3::Zero());
    tc.attach(s);
    s.initialize();
    const int reps = 50;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) tc.compute(s);
    const double per = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
    std::printf("bench (%d thread%s): %zu particles near, %zu touching, %zu contacts, %zu triangles: "
                "%.3f ms per step, candidate build %.3f ms\n",
                threads, threads > 1 ? "s" : "", tc.load().particles_near, tc.load().particles_touching,
                tc.load().contacts, mesh.size(), per * 1e3, tc.last_build_seconds() * 1e3);
    CHECK(tc.load().particles_near > 19000);
  }
}
