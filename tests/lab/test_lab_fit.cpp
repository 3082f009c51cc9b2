// Lab measurements on synthetic data, the size and speed guards, and case errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "case_io/lab_case.hpp"
#include "lab/aor.hpp"
#include "lab/fit.hpp"
#include "lab/shear.hpp"

namespace {

// Particles filling a cone of base radius Rb and slope angle alpha standing on z = 0, placed by
// rejection on a jittered grid; radius r; positions jittered by `noise` (m).
void cone(double alpha_deg, double Rb, double r, double noise, std::uint64_t seed, std::vector<dem::Vec3>& x,
          std::vector<double>& rad) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> nz(0.0, 1.0);
  const double t = std::tan(alpha_deg * std::numbers::pi / 180);
  const double H = Rb * t, s = 2 * r;
  for (double px = -Rb; px <= Rb; px += s)
    for (double py = -Rb; py <= Rb; py += s)
      for (double pz = r; pz <= H; pz += s) {
        const dem::Vec3 p(px + 0.3 * s * u(g), py + 0.3 * s * u(g), pz + 0.3 * s * u(g));
        const double surf = H - t * std::hypot(p.x(), p.y());
        if (p.z() + r > surf) continue;   // inside the cone, top below the surface
        x.push_back(p + dem::Vec3(0, 0, noise * nz(g)));
        rad.push_back(r);
      }
}

}  // namespace

TEST_CASE("fit_line returns a known line and R^2 = 1, refuses degenerate input", "[lab]") {
  std::vector<double> x{0, 1, 2, 3}, y{1, 3, 5, 7};
  const lab::LineFit f = lab::fit_line(x, y);
  CHECK(f.slope == Approx(2.0).margin(1e-12));
  CHECK(f.intercept == Approx(1.0).margin(1e-12));
  CHECK(f.r2 == Approx(1.0).margin(1e-12));
  CHECK_THROWS_AS(lab::fit_line({1.0}, {2.0}), std::invalid_argument);
  CHECK_THROWS_AS(lab::fit_line({1.0, 1.0}, {2.0, 3.0}), std::invalid_argument);
}

TEST_CASE("measure_pile returns the known angle of synthetic cones (8 and 16 planes, with noise)", "[lab]") {
  for (double alpha : {20.0, 30.0, 40.0}) {
    for (double noise : {0.0, 0.3e-3}) {
      std::vector<dem::Vec3> x;
      std::vector<double> r;
      cone(alpha, 0.08, 1.25e-3, noise, 7, x, r);
      for (int planes : {8, 16}) {
        lab::PileOptions o;
        o.planes = planes;
        const lab::PileResult p = lab::measure_pile(x, r, 0, 0, 0, 2.5e-3, o);
        INFO("alpha " << alpha << " noise " << noise << " planes " << planes << " -> " << p.angle_deg << " +- "
                      << p.angle_std_deg << " over " << p.valid_flanks << " flanks");
        CHECK(p.valid_flanks == 2 * planes);
        CHECK(p.angle_deg == Approx(alpha).margin(1.5));
        CHECK(p.plane_angle_deg.size() == static_cast<std::size_t>(planes));
        // the toe: no particle fits where the cone is thinner than one diameter
        const double toe = 0.08 - 2 * 1.25e-3 / std::tan(alpha * std::numbers::pi / 180);
        CHECK(p.mean_extent == Approx(toe).margin(2.5e-3));
      }
    }
  }
}

TEST_CASE("measure_pile: per-flank angles of an asymmetric pile, stray particles ignored", "[lab]") {
  // a wedge-like pile: steeper on +x (35 deg) than on -x (25 deg), as a sheet of surface spheres
  std::vector<dem::Vec3> x;
  std::vector<double> r;
  const double d = 2e-3;
  for (double s = -0.06; s <= 0.06; s += 0.5 * d) {
    const double a = s > 0 ? 35.0 : 25.0;
    const double zt = 0.03 - std::tan(a * std::numbers::pi / 180) * std::abs(s);
    if (zt < 0.5 * d) continue;
    for (double y = -0.06; y <= 0.06; y += 0.5 * d) {
      x.emplace_back(s, y, zt - 0.5 * d);
      r.push_back(0.5 * d);
    }
  }
  x.emplace_back(0.2, 0.0, 0.001);   // a stray particle far away
  r.push_back(0.5 * d);
  lab::PileOptions o;
  o.planes = 8;
  const lab::PileResult p = lab::measure_pile(x, r, 0, 0, 0, d, o);
  const lab::FlankResult& east = p.flanks[0];   // plane 0 (azimuth 0), side +1: +x
  const lab::FlankResult& west = p.flanks[1];
  CHECK(east.side == 1);
  CHECK(east.angle_deg == Approx(35.0).margin(1.0));
  CHECK(west.angle_deg == Approx(25.0).margin(1.0));
  CHECK(east.extent < 0.06);   // the stray at 0.2 m is not part of the pile
}

TEST_CASE("fit_mohr_coulomb recovers c and phi from synthetic pairs (exact and noisy)", "[lab]") {
  const double c = 20e3, phi = 32.0;
  std::vector<double> s{50e3, 100e3, 200e3, 300e3}, t;
  for (double v : s) t.push_back(c + v * std::tan(phi * std::numbers::pi / 180));
  lab::MohrCoulomb m = lab::fit_mohr_coulomb(s, t);
  CHECK(m.cohesion == Approx(c).epsilon(1e-9));
  CHECK(m.friction_angle_deg == Approx(phi).epsilon(1e-9));
  std::vector<double> tn = t;
  tn[0] += 1.5e3;
  tn[1] -= 1.0e3;
  tn[2] += 0.5e3;
  tn[3] -= 1.0e3;
  m = lab::fit_mohr_coulomb(s, tn);
  CHECK(m.cohesion == Approx(c).margin(2.5e3));
  CHECK(m.friction_angle_deg == Approx(phi).margin(0.5));
  CHECK(m.r2 < 1.0);
  CHECK_THROWS_AS(lab::fit_mohr_coulomb({100e3, 100e3}, {60e3, 61e3}), std::invalid_argument);
}

TEST_CASE("size rule: a cylinder or box narrower than 10 particle diameters is refused", "[lab]") {
  lab::AorSpec a;
  a.soil.diameter_mean = 2.5e-3;
  a.soil.diameter_std = 0.25e-3;   // d_max = 3 mm
  a.cylinder_diameter = 0.029;     // 9.67 d_max
  try {
    a.validate();
    FAIL("a 9.67-diameter cylinder was accepted");
  } catch (const lab::LabError& e) {
    const std::string m = e.what();
    CHECK(m.find("cylinder_diameter") != std::string::npos);
    CHECK(m.find("9.67 particle diameters") != std::string::npos);
  }
  a.cylinder_diameter = 0.030;     // exactly 10 d_max
  CHECK_NOTHROW(a.validate());
  lab::ShearSpec s;
  s.box_diameter = 0.025;
  CHECK_THROWS_AS(s.validate(), lab::LabError);
}

TEST_CASE("inertial-number guard refuses a too-fast shear speed and reports I", "[lab]") {
  lab::ShearSpec s;   // 2.5 mm soil, 61.8 mm box, 36 mm specimen: band = 25 mm
  s.shear_speed = 1e-3;
  // I = (v / h_band) d sqrt(rho / sigma) = 0.04 x 2.5e-3 x sqrt(1810 / 1e5)
  CHECK(s.inertial_number(100e3) == Approx(0.04 * 2.5e-3 * std::sqrt(0.0181)).epsilon(1e-12));
  CHECK_NOTHROW(s.validate());
  s.shear_speed = 0.1;   // I = 1.35e-3
  try {
    s.validate();
    FAIL("I = 1.35e-3 was accepted");
  } catch (const lab::LabError& e) {
    const std::string m = e.what();
    CHECK(m.find("inertial number") != std::string::npos);
    CHECK(m.find("max_inertial_number") != std::string::npos);
  }
  s.max_inertial_number = 2e-3;
  CHECK_NOTHROW(s.validate());
  s.normal_stress = {100e3, 25e3};   // the smallest stress decides: I doubles
  CHECK_THROWS_AS(s.validate(), lab::LabError);
}

namespace {
std::string write_case(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("lab_case_" + name + ".toml");
  std::ofstream(p) << text;
  return p.string();
}
std::string case_error(const std::string& path, const std::string& need = "") {
  trench::cases::LabCase c;
  try {
    trench::cases::load_lab_case(path, c, need);
  } catch (const trench::cases::CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("lab case: the shipped cases load, errors name file, line and key", "[lab]") {
  for (const char* f : {"aor_surface.toml", "aor_middle.toml", "aor_deep.toml", "shear_surface.toml", "shear_middle.toml",
                        "shear_deep.toml", "aor_tiny.toml", "shear_tiny.toml"}) {
    trench::cases::LabCase c;
    INFO(f);
    CHECK_NOTHROW(trench::cases::load_lab_case(std::string(TRENCH_SOURCE_DIR) + "/cases/lab/" + f, c));
  }
  trench::cases::LabCase c;
  trench::cases::load_lab_case(std::string(TRENCH_SOURCE_DIR) + "/cases/lab/aor_middle.toml", c, "aor");
  CHECK(c.layer == "middle");
  CHECK(c.aor.soil.layer.soil_soil.rolling_friction == Approx(0.198));

  std::string p = write_case("unknown", "[lab]\nlayer = \"surface\"\n[lab.aor]\ncylinder_diameter = 0.05\nfill_hieght = 0.05\n");
  std::string m = case_error(p);
  CHECK(m.find(p) != std::string::npos);
  CHECK(m.find("fill_hieght") != std::string::npos);
  CHECK(m.find(":5:") != std::string::npos);

  p = write_case("layer", "[lab]\n\nlayer = \"topsoil\"\n");
  m = case_error(p);
  CHECK(m.find("'layer'") != std::string::npos);
  CHECK(m.find(":3:") != std::string::npos);

  p = write_case("small", "[lab]\nparticle_diameter_mean = 5e-3\nparticle_diameter_std = 0\n[lab.aor]\n\ncylinder_diameter = 0.04\n");
  m = case_error(p);
  CHECK(m.find("cylinder_diameter") != std::string::npos);
  CHECK(m.find(":6:") != std::string::npos);
  CHECK(m.find("8.00 particle diameters") != std::string::npos);

  p = write_case("fast", "[lab]\n[lab.shear]\nnormal_stress_kPa = [50, 100]\nshear_speed = 0.5\n");
  m = case_error(p);
  CHECK(m.find("'shear_speed'") != std::string::npos);
  CHECK(m.find(":4:") != std::string::npos);
  CHECK(m.find("inertial number") != std::string::npos);

  p = write_case("stress", "[lab]\n[lab.shear]\nnormal_stress_kPa = [100, -5]\n");
  m = case_error(p);
  CHECK(m.find("normal_stress_kPa") != std::string::npos);
  CHECK(m.find(":3:") != std::string::npos);

  p = write_case("soil", "[lab]\n[lab.soil]\nrolling_friction = -0.1\n");
  m = case_error(p);
  CHECK(m.find("rolling_friction") != std::string::npos);
  CHECK(m.find("lab.soil") != std::string::npos);

  p = write_case("need", "[lab]\nlayer = \"deep\"\n");
  m = case_error(p, "shear");
  CHECK(m.find("[lab.shear]") != std::string::npos);
}
