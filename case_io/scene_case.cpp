#include "case_io/scene_case.hpp"

#include <limits>

#include <cmath>
#include <random>
#include <set>

#include "case_io/interaction_reader.hpp"

namespace trench::cases {

void read_simulation(TableReader& r, dem::SimulationParams& p, RunControl& rc) {
  p.dt = r.positive("dt");
  rc.duration = r.positive("duration");
  p.gravity = r.vec3("gravity", dem::Vec3(0, 0, -9.81));
  rc.output_interval = r.non_negative("output_interval", 0.0);
  const long long th = r.integer("threads", 1);
  if (th < 1 || th > 256) r.fail("threads", "an integer in [1, 256]");
  p.threads = static_cast<int>(th);
  const long long seed = r.integer("seed", 1);
  if (seed < 0) r.fail("seed", "an integer >= 0");
  rc.seed = static_cast<unsigned long long>(seed);
  p.skin = r.non_negative("skin", 0.0);
  p.time_step_fraction = r.positive("time_step_fraction", 0.3);
  if (p.time_step_fraction > 1) r.fail("time_step_fraction", "a fraction in (0, 1]");
  p.force_time_step = r.boolean("force_time_step", false);
  p.max_impact_velocity = r.positive("max_impact_velocity", 2.0);
  const long long se = r.integer("sort_every_rebuilds", 10);
  if (se < 0) r.fail("sort_every_rebuilds", "an integer >= 0");
  p.sort_every_rebuilds = static_cast<int>(se);
  if (r.has("bond_formation_time")) rc.bond_formation_time = r.number("bond_formation_time");
  // periodic axes (dem/periodic.hpp): periodic = [x, y, z] booleans with the box's periodic_lo and
  // periodic_hi (only the periodic axes' entries are used); the engine checks the box
  p.periodic.axis = r.bool3("periodic", {false, false, false});
  if (p.periodic.any()) {
    p.periodic.lo = r.vec3("periodic_lo");
    p.periodic.hi = r.vec3("periodic_hi");
    for (int k = 0; k < 3; ++k)
      if (p.periodic.axis[k] && !(p.periodic.hi[k] > p.periodic.lo[k]))
        r.fail("periodic_hi", "each periodic axis's bound above its periodic_lo bound");
  }
}

void read_materials(const toml::array* a, const std::string& file, dem::MaterialTable& m) {
  if (!a || a->empty()) throw CaseError(file + ": expected at least one [[materials]] table");
  int k = 0;
  for (const auto& node : *a) {
    TableReader r(*node.as_table(), file, "materials." + std::to_string(k++));
    dem::Material mat;
    mat.name = r.string("name");
    mat.density = r.positive("density");
    mat.poisson = r.number("poisson");
    if (!(mat.poisson > -1 && mat.poisson < 0.5)) r.fail("poisson", "a Poisson's ratio in (-1, 0.5)");
    if (r.has("shear_modulus")) mat.shear_modulus = r.positive("shear_modulus");
    if (r.has("youngs_modulus")) mat.youngs_modulus = r.positive("youngs_modulus");
    if (mat.shear_modulus <= 0 && mat.youngs_modulus <= 0)
      r.fail("shear_modulus", "shear_modulus or youngs_modulus (Pa, > 0)");
    r.finish();
    try {
      m.add_material(mat);
    } catch (const std::exception& e) {
      throw CaseError(r.location("name") + ": " + e.what());
    }
  }
}

void read_interactions(const toml::array* a, const std::string& file, dem::MaterialTable& m) {
  if (!a) return;
  int k = 0;
  for (const auto& node : *a) {
    TableReader r(*node.as_table(), file, "interactions." + std::to_string(k++));
    const std::string na = r.string("a"), nb = r.string("b");
    const int ia = m.find(na), ib = m.find(nb);
    if (ia < 0) r.fail("a", "the name of a [[materials]] entry");
    if (ib < 0) r.fail("b", "the name of a [[materials]] entry");
    if (m.has_interaction(ia, ib)) r.fail("a", "one entry per pair of materials (this pair is defined twice)");
    dem::InteractionParams p;
    read_interaction(r, p, {}, "'" + na + "'-'" + nb + "'");
    r.finish();
    try {
      m.set_interaction(ia, ib, p);
    } catch (const std::exception& e) {
      throw CaseError(r.location("a") + ": " + e.what());
    }
  }
}

void read_walls(const toml::array* a, const std::string& file, const dem::MaterialTable& m,
                std::vector<dem::Wall>& walls) {
  if (!a) return;
  int k = 0;
  for (const auto& node : *a) {
    TableReader r(*node.as_table(), file, "walls." + std::to_string(k));
    const std::string type = r.string("type");
    const std::string name = r.string("name", type + std::to_string(k));
    ++k;
    const std::string mname = r.string("material");
    const int mi = m.find(mname);
    if (mi < 0) r.fail("material", "the name of a [[materials]] entry");
    const dem::Vec3 vel = r.vec3("velocity", dem::Vec3::Zero());
    const double t0 = r.non_negative("start_time", 0.0);
    const double t1 = r.number("end_time", INFINITY);
    if (!(t1 > t0)) r.fail("end_time", "a time after start_time");
    std::vector<dem::Wall> made;
    if (type == "plane") {
      dem::Wall w;
      w.type = dem::WallType::Plane;
      w.point = r.vec3("point");
      dem::Vec3 n = r.vec3("normal");
      if (n.norm() < 1e-12) r.fail("normal", "a non-zero normal vector");
      w.normal = n.normalized();
      made.push_back(w);
    } else if (type == "box") {
      dem::Vec3 lo = r.vec3("min"), hi = r.vec3("max");
      if (!(hi.array() > lo.array()).all()) r.fail("max", "a corner greater than min in x, y and z");
      made = dem::make_box(name, lo, hi, mi);
    } else if (type == "cylinder") {
      dem::Wall w;
      w.type = dem::WallType::Cylinder;
      w.base = r.vec3("base");
      dem::Vec3 ax = r.vec3("axis", dem::Vec3::UnitZ());
      if (ax.norm() < 1e-12) r.fail("axis", "a non-zero axis vector");
      w.axis = ax.normalized();
      w.radius = r.positive("radius");
      w.height = r.positive("height");
      made.push_back(w);
    } else {
      r.fail("type", "\"plane\", \"box\" or \"cylinder\"");
    }
    r.finish();
    for (auto& w : made) {
      if (w.name.empty()) w.name = name;
      w.material = mi;
      w.velocity = vel;
      w.start_time = t0;
      w.end_time = t1;
      walls.push_back(w);
    }
  }
}

void load_scene(const std::string& path, SceneCase& out) {
  out.path = path;
  toml::table root = parse_file(path);
  TableReader top(root, path, "top level");
  const toml::table* sim = top.subtable("simulation");
  if (!sim) throw CaseError(path + ": missing [simulation] table (dt, duration, ...)");
  {
    TableReader r(*sim, path, "simulation");
    read_simulation(r, out.sim.params, out.run);
    r.finish();
  }
  read_materials(top.array_of_tables("materials"), path, out.sim.materials);
  read_interactions(top.array_of_tables("interactions"), path, out.sim.materials);
  read_walls(top.array_of_tables("walls"), path, out.sim.materials, out.sim.walls);
  if (const toml::array* ps = top.array_of_tables("particles")) {
    std::set<dem::Id> ids;
    int k = 0;
    for (const auto& node : *ps) {
      TableReader r(*node.as_table(), path, "particles." + std::to_string(k));
      const long long id = r.integer("id", k + 1);
      if (id < 0) r.fail("id", "an integer >= 0");
      if (!ids.insert(id).second) r.fail("id", "a unique particle id");
      const double rad = r.positive("radius");
      const std::string mname = r.string("material");
      const int mi = out.sim.materials.find(mname);
      if (mi < 0) r.fail("material", "the name of a [[materials]] entry");
      const dem::Vec3 x = r.vec3("position");
      const dem::Vec3 v = r.vec3("velocity", dem::Vec3::Zero());
      const dem::Vec3 w = r.vec3("angular_velocity", dem::Vec3::Zero());
      r.finish();
      out.sim.particles.add(id, rad, out.sim.materials.material(mi).density, mi, x, v, w);
      ++k;
    }
  }
  if (const toml::array* bs = top.array_of_tables("particle_blocks")) {
    int k = 0;
    dem::Id next = 1;
    for (auto i : out.sim.particles.id) next = std::max(next, i + 1);
    for (const auto& node : *bs) {
      TableReader r(*node.as_table(), path, "particle_blocks." + std::to_string(k));
      const std::string mname = r.string("material");
      const int mi = out.sim.materials.find(mname);
      if (mi < 0) r.fail("material", "the name of a [[materials]] entry");
      const dem::Vec3 lo = r.vec3("min"), hi = r.vec3("max");
      if (!(hi.array() > lo.array()).all()) r.fail("max", "a corner greater than min in x, y and z");
      const double rad = r.positive("radius");
      const double sd = r.non_negative("radius_std", 0.0);
      if (sd > 0.3 * rad) r.fail("radius_std", "a standard deviation <= 0.3 x radius");
      const double gap = r.non_negative("gap", 0.1);
      const dem::Vec3 vel = r.vec3("velocity", dem::Vec3::Zero());
      const long long maxn = r.integer("max_particles", 1000000);
      if (maxn < 1) r.fail("max_particles", "an integer >= 1");
      r.finish();
      std::mt19937_64 rng(out.run.seed * 1000003ULL + static_cast<unsigned long long>(k));
      std::normal_distribution<double> nd(rad, sd > 0 ? sd : 1.0);
      const double rmax = rad + 2 * sd;
      const double spacing = 2 * rmax * (1 + gap);
      std::uniform_real_distribution<double> jit(-0.5 * (spacing - 2 * rmax), 0.5 * (spacing - 2 * rmax));
      // lattice sites per axis, capped (in floating point, before the conversion) at what
      // max_particles can use: a block of 1e30 m must neither overflow int nor loop for ever
      const double cap = static_cast<double>(std::min<long long>(maxn, std::numeric_limits<int>::max()));
      const Eigen::Vector3i n = ((hi - lo).array() / spacing).floor().min(cap).max(0.0).cast<int>();
      long long count = 0;
      for (int iz = 0; iz < n.z() && count < maxn; ++iz)
        for (int iy = 0; iy < n.y() && count < maxn; ++iy)
          for (int ix = 0; ix < n.x(); ++ix) {
            if (++count > maxn) break;
            double ri = rad;
            if (sd > 0) do { ri = nd(rng); } while (std::abs(ri - rad) > 2 * sd);
            dem::Vec3 x = lo + spacing * dem::Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
            x += dem::Vec3(jit(rng), jit(rng), jit(rng));
            out.sim.particles.add(next++, ri, out.sim.materials.material(mi).density, mi, x, vel);
          }
      if (count == 0) r.fail("max", "a block at least one particle spacing (" + std::to_string(spacing) + " m) wide");
      ++k;
    }
  }
  top.finish();
}

}  // namespace trench::cases
