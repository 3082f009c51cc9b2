#include "viz_offscreen/paraview.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "viz_offscreen/atomic_file.hpp"

namespace viz {
namespace {

void write_polydata(const std::filesystem::path& path, vtkPolyData* pd) {
  detail::write_atomically(path, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(pd);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();  // raw binary, not base64
    w->SetCompressorTypeToZLib();
    w->SetHeaderTypeToUInt64();
    if (w->Write() != 1 || w->GetErrorCode() != 0)
      throw std::runtime_error("viz: writing " + path.string() + " failed");
  });
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string step_name(const std::string& name, const char* what, std::size_t step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", step);
  return name + "_" + what + "_" + buf + ".vtp";
}

}  // namespace

void write_particles_vtp(const std::filesystem::path& path, const ParticleView& p,
                         std::span<const NamedScalars> extra) {
  validate(p);
  const auto n = static_cast<vtkIdType>(p.position.size());
  std::set<std::string> names{"radius"};
  if (!p.velocity.empty()) names.insert("velocity");
  if (!p.layer.empty()) names.insert("layer");
  auto claim = [&](const std::string& name) {
    if (name.empty()) throw std::invalid_argument("viz::write_particles_vtp: unnamed array");
    if (!names.insert(name).second)
      throw std::invalid_argument("viz::write_particles_vtp: array name '" + name +
                                  "' used twice");
  };
  if (!p.scalar.empty()) claim(p.scalar_name);
  for (const auto& e : extra) {
    claim(e.name);
    if (static_cast<vtkIdType>(e.values.size()) != n)
      throw std::invalid_argument("viz::write_particles_vtp: array '" + e.name + "' has " +
                                  std::to_string(e.values.size()) + " values for " +
                                  std::to_string(n) + " particles");
  }

  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n);
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(n, n);
  for (vtkIdType i = 0; i < n; ++i) {
    pts->SetPoint(i, p.position[i].data());
    verts->InsertNextCell(1, &i);
  }
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetVerts(verts);
  auto* data = pd->GetPointData();

  auto add_scalars = [&](const std::string& name, std::span<const double> v) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, v[i]);
    data->AddArray(a);
  };
  add_scalars("radius", p.radius);
  if (!p.velocity.empty()) {
    vtkNew<vtkDoubleArray> a;
    a->SetName("velocity");
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i) a->SetTypedTuple(i, p.velocity[i].data());
    data->AddArray(a);
    data->SetActiveVectors("velocity");
  }
  if (!p.layer.empty()) {
    vtkNew<vtkIntArray> a;
    a->SetName("layer");
    a->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, p.layer[i]);
    data->AddArray(a);
  }
  if (!p.scalar.empty()) {
    add_scalars(p.scalar_name, p.scalar);
    data->SetActiveScalars(p.scalar_name.c_str());
  }
  for (const auto& e : extra) add_scalars(e.name, e.values);
  write_polydata(path, pd);
}

void write_mesh_vtp(const std::filesystem::path& path, std::span<const MeshView> meshes) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  vtkNew<vtkCellArray> tris;
  vtkNew<vtkIntArray> id;
  id->SetName("mesh_id");
  for (std::size_t k = 0; k < meshes.size(); ++k) {
    const auto& m = meshes[k];
    validate(m);
    const vtkIdType base = pts->GetNumberOfPoints();
    for (const auto& v : m.vertices) {
      const Eigen::Vector3d w = m.pose * v;
      pts->InsertNextPoint(w.data());
    }
    for (const auto& t : m.triangles) {
      const vtkIdType ids[3] = {base + t[0], base + t[1], base + t[2]};
      tris->InsertNextCell(3, ids);
      id->InsertNextValue(static_cast<int>(k));
    }
  }
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetPolys(tris);
  if (meshes.size() > 1) pd->GetCellData()->AddArray(id);
  write_polydata(path, pd);
}

void write_mesh_vtp(const std::filesystem::path& path, const MeshView& mesh) {
  write_mesh_vtp(path, std::span<const MeshView>(&mesh, 1));
}

PvdCollection::PvdCollection(std::filesystem::path pvd_path) : path_(std::move(pvd_path)) {}

void PvdCollection::add(double time, const std::filesystem::path& file, int part) {
  std::filesystem::path rel = file;
  if (file.is_absolute()) {
    const auto base = std::filesystem::absolute(path_).parent_path();
    rel = file.lexically_relative(base);
    if (rel.empty()) rel = file;
  }
  entries_.push_back({time, part, rel.generic_string()});
  write();
}

void PvdCollection::write() const {
  std::ostringstream os;
  os.precision(17);
  os << "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "  <Collection>\n";
  for (const auto& e : entries_)
    os << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"" << e.part
       << "\" file=\"" << xml_escape(e.file) << "\"/>\n";
  os << "  </Collection>\n</VTKFile>\n";
  detail::write_text_atomically(path_, os.str());
}

ParaViewSeries::ParaViewSeries(std::filesystem::path folder, std::string name)
    : folder_(std::move(folder)),
      name_(std::move(name)),
      particles_(folder_ / (name_ + "_particles.pvd")),
      tool_(folder_ / (name_ + "_tool.pvd")) {}

void ParaViewSeries::write_step(double time, const ParticleView& particles,
                                std::span<const MeshView> meshes,
                                std::span<const NamedScalars> extra) {
  const std::string pfile = step_name(name_, "particles", step_);
  write_particles_vtp(folder_ / pfile, particles, extra);
  std::string tfile;
  if (!meshes.empty()) {
    tfile = step_name(name_, "tool", step_);
    write_mesh_vtp(folder_ / tfile, meshes);
  }
  particles_.add(time, pfile);
  if (!tfile.empty()) tool_.add(time, tfile);
  ++step_;
}

}  // namespace viz
