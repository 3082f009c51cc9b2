// Direct tension (lab/tension.hpp): the closed form on a lattice of bonded columns, the grips,
// the tiny specimen (bonded, unbonded, deterministic) and the [lab.tension] case errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "case_io/lab_case.hpp"
#include "dem/bonds.hpp"
#include "lab/grip.hpp"
#include "lab/tension.hpp"

namespace {

constexpr double kR = 2e-3;          // lattice sphere radius, m
constexpr int kN = 3, kLayers = 6;   // kN x kN columns, kLayers spheres high

lab::LabSoil lattice_soil(double sigma_max, double disk_scale) {
  lab::LabSoil s;
  s.diameter_mean = 2 * kR;
  s.diameter_std = 0;
  s.gravity = dem::Vec3::Zero();
  auto& ss = s.layer.soil_soil;
  ss.surface_energy = 0;
  ss.bond.enabled = true;
  ss.bond.normal_stiffness = ss.bond.shear_stiffness = 1e11;
  ss.bond.normal_strength = sigma_max;
  ss.bond.shear_strength = 1e9;
  ss.bond.disk_scale = disk_scale;
  ss.bond.stiffness_spread = ss.bond.strength_spread = 0;
  return s;
}

// Simple cubic lattice of touching spheres (spacing 2r), bonded to its six neighbours, pulled
// along the columns by its bottom and top layers.
lab::TensionRun pull_lattice(const lab::LabSoil& soil, bool bonded, double speed, double max_strain, std::size_t* formed) {
  dem::Simulation sim;
  const lab::LabSetup su = lab::setup_lab(soil, sim, bonded);
  dem::Id id = 1;
  for (int k = 0; k < kLayers; ++k)
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j)
        sim.particles.add(id++, kR, soil.layer.soil.density, su.soil, dem::Vec3(2 * kR * i, 2 * kR * j, kR + 2 * kR * k));
  std::unique_ptr<dem::BondModel> bonds;
  if (bonded) bonds = std::make_unique<dem::BondModel>(sim, 1);
  sim.initialize();
  if (bonds) *formed = bonds->form_bonds();
  lab::PullSpec ps;
  ps.area = kN * kN * 4 * kR * kR;
  ps.grip_thickness = 2 * kR;
  ps.pull_speed = speed;
  ps.ramp_time = 2e-3;
  ps.max_strain = max_strain;
  ps.stop_fraction = 0;
  ps.record_every = 10;
  lab::TensionRun run;
  lab::pull_apart(sim, bonds.get(), ps, run);
  if (bonds) run.bonds_broken = bonds->broken();
  return run;
}

}  // namespace

TEST_CASE("tension closed form: bonded columns break at n sigma_max pi R_b^2", "[lab][tension]") {
  // R_b = 0.5 r; sigma_max = 1 MPa breaks at a stretch of sigma_max / S_n = 10 um, before the
  // separation at 0.02 (r_i + r_j) = 80 um. Every column's 5 bonds in series carry the same force.
  const double sigma_max = 1e6, scale = 0.5;
  std::size_t formed = 0;
  const lab::TensionRun r = pull_lattice(lattice_soil(sigma_max, scale), true, 0.01, 0.01, &formed);
  const double Ab = std::numbers::pi * std::pow(scale * kR, 2);
  const double f_expected = kN * kN * sigma_max * Ab;
  const double s_expected = sigma_max * std::numbers::pi * scale * scale / 4;   // sigma_max x bonded area fraction
  const double gauge = (kLayers - 2) * 2 * kR;
  const double strain_expected = (kLayers - 1) * sigma_max / 1e11 / gauge;
  std::printf("tension lattice (stress): %zu bonds, peak %.4f N (closed form %.4f N), sigma_t %.2f kPa (closed form %.2f kPa), "
              "strain at peak %.3e (closed form %.3e), ideal %.2f kPa, gauge %.2f mm\n",
              formed, r.peak_force, f_expected, r.peak_stress / 1e3, s_expected / 1e3, r.peak_strain, strain_expected,
              r.bound.ideal / 1e3, 1e3 * r.gauge_length);
  CHECK(formed == static_cast<std::size_t>(kN * kN * (kLayers - 1) + 2 * kLayers * kN * (kN - 1)));
  CHECK(r.gauge_length == Approx(gauge).epsilon(1e-9));
  CHECK(r.peak_force == Approx(f_expected).epsilon(0.01));
  CHECK(r.peak_stress == Approx(s_expected).epsilon(0.01));
  CHECK(r.bound.ideal == Approx(s_expected).epsilon(1e-9));   // the closed form, from the bonds themselves
  CHECK(r.peak_strain == Approx(strain_expected).epsilon(0.03));
  CHECK(r.bonds_separated_pull == 0);
  CHECK(r.bonds_broken_pull >= static_cast<std::size_t>(kN * kN));
  CHECK(r.samples.back().force == Approx(0).margin(1e-6 * f_expected));   // nothing holds after the break
  CHECK(r.lost == 0);
}

TEST_CASE("tension closed form: bonds that separate first break at n S_n A_b 0.02 (r_i + r_j)", "[lab][tension]") {
  const double scale = 1.0;
  std::size_t formed = 0;
  const lab::TensionRun r = pull_lattice(lattice_soil(1e8, scale), true, 0.02, 0.05, &formed);
  const double Ab = std::numbers::pi * std::pow(scale * kR, 2);
  const double f_expected = kN * kN * 1e11 * Ab * 0.02 * 2 * kR;
  std::printf("tension lattice (separation): peak %.3f N (closed form %.3f N), sigma_t %.1f kPa, ideal %.1f kPa, %zu separated\n",
              r.peak_force, f_expected, r.peak_stress / 1e3, r.bound.ideal / 1e3, r.bonds_separated_pull);
  CHECK(r.peak_force == Approx(f_expected).epsilon(0.01));
  CHECK(r.bound.ideal * (kN * kN * 4 * kR * kR) == Approx(f_expected).epsilon(1e-6));
  CHECK(r.bonds_separated_pull > 0);
}

TEST_CASE("tension closed form: an unbonded lattice without adhesion carries nothing", "[lab][tension]") {
  std::size_t formed = 0;
  const lab::TensionRun r = pull_lattice(lattice_soil(1e6, 0.5), false, 0.01, 0.01, &formed);
  CHECK(std::abs(r.peak_force) < 1e-9);
  CHECK(r.bonds_formed == 0);
}

TEST_CASE("grips: a gripped particle moves at its prescribed velocity and its own weight is not its load", "[lab][tension]") {
  lab::LabSoil soil = lattice_soil(1e6, 1.0);
  soil.gravity = dem::Vec3(0, 0, -9.81);
  dem::Simulation sim;
  const lab::LabSetup su = lab::setup_lab(soil, sim, false);
  sim.particles.add(7, kR, soil.layer.soil.density, su.soil, dem::Vec3(0, 0, 0));
  sim.particles.add(8, kR, soil.layer.soil.density, su.soil, dem::Vec3(0, 0, 1.0));   // free, falls
  sim.initialize();
  auto grips = lab::ParticleGrips::attach(sim);
  const dem::Vec3 v(0.01, -0.02, 0.03);
  const int g = grips->add({7}, v);
  CHECK_THROWS_WITH(grips->add({7}, v), Catch::Contains("in two grips"));
  CHECK_THROWS_WITH(grips->add({99}, v), Catch::Contains("no particle with id 99"));
  const int n = 1000;
  sim.run(n);
  const double t = n * sim.params.dt;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    if (sim.particles.id[i] == 7) {
      CHECK((sim.particles.x[i] - v * t).norm() < 1e-12);
      CHECK((sim.particles.v[i] - v).norm() == 0);
    } else {
      CHECK(sim.particles.x[i].z() < 1.0 - 0.4 * 9.81 * t * t);
    }
  }
  CHECK(grips->load(g).norm() < 1e-15);
  CHECK(grips->size(g) == 1);
}

namespace {
lab::TensionSpec tiny() {
  trench::cases::LabCase c;
  trench::cases::load_lab_case(std::string(TRENCH_SOURCE_DIR) + "/cases/lab/tension_tiny.toml", c, "tension");
  return c.tension;
}
lab::TensionRun run_tiny(const lab::TensionSpec& s, const char* what) {
  dem::Simulation sim;
  const lab::TensionRun r = lab::run_tension(s, sim);
  std::printf("tension tiny (%s): %zu particles (%zu lost), %zu bonds (%zu broken in the release, %zu in the pull, %zu of them by "
              "separation), %lld steps, %.1f s: sigma_t %.3f kPa at strain %.4f (start force %.3f N), ideal %.2f kPa, failure "
              "plane %.1f mm of %.1f mm\n",
              what, r.particles, r.lost, r.bonds_formed, r.bonds_broken_release, r.bonds_broken_pull, r.bonds_separated_pull,
              r.steps, r.wall_seconds, r.peak_stress / 1e3, r.peak_strain, r.start_force, r.bound.ideal / 1e3,
              1e3 * (r.failure_height - r.bottom), 1e3 * (r.top - r.bottom));
  return r;
}
}  // namespace

TEST_CASE("tension tiny: a bonded specimen breaks across one plane, deterministically, and unbonded only JKR holds", "[lab][tension]") {
  lab::TensionSpec s = tiny();
  s.soil.threads = 2;
  const lab::TensionRun a = run_tiny(s, "bonded"), b = run_tiny(s, "bonded, again");
  REQUIRE(a.samples.size() == b.samples.size());
  bool same = a.steps == b.steps && a.bonds_broken == b.bonds_broken;
  for (std::size_t k = 0; k < a.samples.size(); ++k) same = same && a.samples[k].force == b.samples[k].force;
  CHECK(same);
  CHECK(a.bonds_formed > 500);
  CHECK(a.peak_stress > 2e3);
  CHECK(a.peak_stress < a.bound.bound);
  CHECK(a.peak_strain > 0);
  CHECK(a.peak_strain < s.max_strain);
  CHECK(std::abs(a.start_force) < 0.1 * a.peak_force);   // released: no preload of the consolidation left on the grips
  CHECK(a.bonds_broken_pull > 0);
  CHECK(a.failure_height > a.bottom + s.grip() - s.soil.mean_diameter());
  CHECK(a.failure_height < a.top - s.grip() + s.soil.mean_diameter());
  CHECK(a.lost == 0);
  CHECK(a.samples.back().force < 0.5 * a.peak_force);   // broken

  lab::TensionSpec u = s;
  u.bonds = false;
  u.soil.layer.soil_soil.surface_energy = 0;
  {   // cohesionless and unbonded, the specimen slumps when the mould goes: nothing to pull, said so
    dem::Simulation sim;
    CHECK_THROWS_WITH(lab::run_tension(u, sim), Catch::Contains("did not stand without its mould") &&
                                                    Catch::Contains("no tensile strength"));
  }
  u.soil.layer.soil_soil.surface_energy = s.soil.layer.soil_soil.surface_energy;
  const lab::TensionRun rj = run_tiny(u, "unbonded, JKR adhesion only");
  CHECK(rj.bonds_formed == 0);
  CHECK(rj.peak_stress < 0.5 * a.peak_stress);
}

namespace {
std::string tension_error(const std::string& edit_from, const std::string& edit_to, const std::string& need = "tension") {
  std::ifstream f(std::string(TRENCH_SOURCE_DIR) + "/cases/lab/tension_tiny.toml");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (!edit_from.empty()) {
    const auto p = text.find(edit_from);
    REQUIRE(p != std::string::npos);
    text.replace(p, edit_from.size(), edit_to);
  }
  const auto path = std::filesystem::temp_directory_path() / "trench-test-tension-bad.toml";
  std::ofstream(path) << text;
  try {
    trench::cases::LabCase c;
    trench::cases::load_lab_case(path.string(), c, need);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("tension case: bad values are refused with the file, the key and what was expected", "[lab][tension]") {
  using Catch::Contains;
  const std::string file = "trench-test-tension-bad.toml";
  CHECK(tension_error("", "") == "");
  const std::string fast = tension_error("pull_speed = 0.01", "pull_speed = 0.5");
  CHECK_THAT(fast, Contains(file) && Contains("'pull_speed'") && Contains("not quasi-static") && Contains("largest admissible speed"));
  CHECK_THAT(tension_error("consolidation_stress_kPa = 10", "consolidation_stress_kPa = -1"),
             Contains(file) && Contains("consolidation_stress_kPa") && Contains("expected"));
  CHECK_THAT(tension_error("max_strain = 0.05", "max_strain = 2"), Contains(file) && Contains("max_strain") && Contains("(0, 1]"));
  CHECK_THAT(tension_error("max_strain = 0.05", "max_strain = 0.05\ngrip_thickness = 0.017"),
             Contains(file) && Contains("'grip_thickness'") && Contains("gauge length"));
  CHECK_THAT(tension_error("max_strain = 0.05", "max_strain = 0.05\nstop_fraction = 1.5"), Contains("stop_fraction") && Contains("[0, 1)"));
  CHECK_THAT(tension_error("max_strain = 0.05", "max_strain = 0.05\npull_sped = 1"), Contains(file) && Contains("pull_sped"));
  CHECK_THAT(tension_error("pull_speed = 0.01", "pull_speed = \"fast\""), Contains(file) && Contains("pull_speed"));
  CHECK_THAT(tension_error("[lab.tension]", "[lab.tensile]"), Contains("tensile"));
  CHECK_THAT(tension_error("[lab.tension]\n", "[lab.shear]\nnormal_stress_kPa = [100]\nshear_speed = 0.01\n[lab.x]\n", "tension"),
             Contains("x"));
}
