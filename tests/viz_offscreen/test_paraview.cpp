#include <catch2/catch.hpp>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/viz_offscreen/synthetic_bed.hpp"
#include "viz_offscreen/viz.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const char* name) {
  auto d = fs::current_path() / "viz_test_output" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& p) {
  vtkNew<vtkXMLPolyDataReader> r;
  REQUIRE(r->CanReadFile(p.c_str()));
  r->SetFileName(p.c_str());
  r->Update();
  return r->GetOutput();
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct PvdEntry {
  double time;
  std::string file;
};

// Parses a .pvd with VTK's XML parser (so it must be well-formed) and lists its data sets.
std::vector<PvdEntry> read_pvd(const fs::path& p) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(p.c_str());
  REQUIRE(parser->Parse() == 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  REQUIRE(root != nullptr);
  REQUIRE(std::string(root->GetName()) == "VTKFile");
  REQUIRE(std::string(root->GetAttribute("type")) == "Collection");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  REQUIRE(coll != nullptr);
  std::vector<PvdEntry> out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    auto* e = coll->GetNestedElement(i);
    REQUIRE(std::string(e->GetName()) == "DataSet");
    double t = 0;
    REQUIRE(e->GetScalarAttribute("timestep", t) == 1);
    out.push_back({t, e->GetAttribute("file")});
  }
  return out;
}

}  // namespace

TEST_CASE("viz_paraview particles .vtp round trip", "[viz]") {
  const auto dir = fresh_dir("vtp_particles");
  const auto bed = viz_test::make_bed(10, 8, 6, 0.01);
  std::vector<double> fx(bed.position.size());
  for (std::size_t i = 0; i < fx.size(); ++i) fx[i] = 0.5 * double(i);
  const viz::NamedScalars extra[] = {{"contact_force", fx}};
  const viz::ParticleView pv{bed.position, bed.radius, bed.damage, "bond_damage", bed.velocity,
                             bed.layer};
  viz::write_particles_vtp(dir / "p.vtp", pv, extra);

  // Binary appended, zlib-compressed.
  const std::string head = slurp(dir / "p.vtp").substr(0, 600);
  CHECK(head.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos);
  CHECK(head.find("format=\"appended\"") != std::string::npos);

  auto pd = read_vtp(dir / "p.vtp");
  const vtkIdType n = static_cast<vtkIdType>(bed.position.size());
  REQUIRE(pd->GetNumberOfPoints() == n);
  CHECK(pd->GetNumberOfVerts() == n);
  auto* data = pd->GetPointData();
  for (const char* name : {"radius", "velocity", "layer", "bond_damage", "contact_force"})
    REQUIRE(data->GetArray(name) != nullptr);
  CHECK(data->GetArray("velocity")->GetNumberOfComponents() == 3);
  for (vtkIdType i : {vtkIdType(0), vtkIdType(n / 2), n - 1}) {
    double p[3];
    pd->GetPoint(i, p);
    CHECK(p[0] == bed.position[i].x());
    CHECK(p[2] == bed.position[i].z());
    CHECK(data->GetArray("radius")->GetTuple1(i) == bed.radius[i]);
    CHECK(data->GetArray("layer")->GetTuple1(i) == bed.layer[i]);
    CHECK(data->GetArray("bond_damage")->GetTuple1(i) == bed.damage[i]);
    CHECK(data->GetArray("contact_force")->GetTuple1(i) == fx[i]);
    CHECK(data->GetArray("velocity")->GetComponent(i, 0) == bed.velocity[i].x());
    CHECK(data->GetArray("velocity")->GetComponent(i, 2) == bed.velocity[i].z());
  }
}

TEST_CASE("viz_paraview optional arrays are left out and bad input refused", "[viz]") {
  const auto dir = fresh_dir("vtp_minimal");
  const auto bed = viz_test::make_bed(4, 4, 4, 0.01);
  viz::write_particles_vtp(dir / "p.vtp", viz::ParticleView{bed.position, bed.radius, {}, "", {}, {}});
  auto pd = read_vtp(dir / "p.vtp");
  CHECK(pd->GetNumberOfPoints() == 64);
  CHECK(pd->GetPointData()->GetNumberOfArrays() == 1);
  CHECK(pd->GetPointData()->GetArray("velocity") == nullptr);

  std::vector<double> short_values(10, 1.0);
  const viz::NamedScalars bad[] = {{"x", short_values}};
  CHECK_THROWS_AS(viz::write_particles_vtp(dir / "q.vtp",
                                           viz::ParticleView{bed.position, bed.radius, {}, "", {}, {}},
                                           bad),
                  std::invalid_argument);
  const viz::NamedScalars dup[] = {{"radius", bed.damage}};
  CHECK_THROWS_AS(viz::write_particles_vtp(dir / "q.vtp",
                                           viz::ParticleView{bed.position, bed.radius, {}, "", {}, {}},
                                           dup),
                  std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "q.vtp"));
}

TEST_CASE("viz_paraview tool mesh .vtp has the pose applied", "[viz]") {
  const auto dir = fresh_dir("vtp_mesh");
  const auto box = viz_test::make_box(0.1, 0.2, 0.3);
  viz::MeshView m{box.vertices, box.triangles, Eigen::Affine3d::Identity()};
  m.pose.translate(Eigen::Vector3d(1.0, 2.0, 3.0));
  m.pose.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  viz::write_mesh_vtp(dir / "tool.vtp", m);
  auto pd = read_vtp(dir / "tool.vtp");
  REQUIRE(pd->GetNumberOfPoints() == 8);
  CHECK(pd->GetNumberOfPolys() == 12);
  for (vtkIdType i = 0; i < 8; ++i) {
    double p[3];
    pd->GetPoint(i, p);
    const Eigen::Vector3d want = m.pose * box.vertices[i];
    CHECK(p[0] == Approx(want.x()).margin(1e-12));
    CHECK(p[1] == Approx(want.y()).margin(1e-12));
    CHECK(p[2] == Approx(want.z()).margin(1e-12));
  }
  // Two meshes: a mesh_id cell array tells them apart.
  const viz::MeshView two[] = {m, viz::MeshView{box.vertices, box.triangles, Eigen::Affine3d::Identity()}};
  viz::write_mesh_vtp(dir / "tools.vtp", two);
  auto pd2 = read_vtp(dir / "tools.vtp");
  CHECK(pd2->GetNumberOfPoints() == 16);
  REQUIRE(pd2->GetCellData()->GetArray("mesh_id") != nullptr);
  CHECK(pd2->GetCellData()->GetArray("mesh_id")->GetTuple1(23) == 1);
}

TEST_CASE("viz_paraview series keeps a valid .pvd after every step", "[viz]") {
  const auto dir = fresh_dir("pvd_series");
  auto bed = viz_test::make_bed(6, 5, 4, 0.01);
  const auto box = viz_test::make_box(0.02, 0.05, 0.1);
  viz::ParaViewSeries series(dir, "run");
  for (int step = 0; step < 3; ++step) {
    for (auto& p : bed.position) p.z() -= 0.001;  // the bed settles
    viz::MeshView tool{box.vertices, box.triangles, Eigen::Affine3d::Identity()};
    tool.pose.translate(Eigen::Vector3d(0.01 * step, 0, 0));
    const viz::MeshView tools[] = {tool};
    series.write_step(0.25 * step,
                      viz::ParticleView{bed.position, bed.radius, {}, "", bed.velocity, bed.layer},
                      tools);
    // After each step the collection lists exactly the steps so far and every file exists.
    for (const auto& pvd : {dir / "run_particles.pvd", dir / "run_tool.pvd"}) {
      const auto entries = read_pvd(pvd);
      REQUIRE(entries.size() == std::size_t(step + 1));
      CHECK(entries.back().time == Approx(0.25 * step));
      for (const auto& e : entries) CHECK(fs::exists(dir / e.file));
    }
  }
  CHECK(series.steps() == 3);
  const auto entries = read_pvd(dir / "run_particles.pvd");
  CHECK(entries[1].file == "run_particles_000001.vtp");
  auto last = read_vtp(dir / entries[2].file);
  CHECK(last->GetNumberOfPoints() == vtkIdType(bed.position.size()));
  double p[3];
  last->GetPoint(0, p);
  CHECK(p[2] == bed.position[0].z());
  auto tool = read_vtp(dir / read_pvd(dir / "run_tool.pvd")[2].file);
  tool->GetPoint(0, p);
  CHECK(p[0] == Approx(0.02));
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}
