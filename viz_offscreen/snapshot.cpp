#include "viz_offscreen/snapshot.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkLegendBoxActor.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointGaussianMapper.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "viz_offscreen/display.hpp"
#include "viz_offscreen/render_util.hpp"

namespace viz {
namespace {

using Clock = std::chrono::steady_clock;

// Unit icosphere with exact normals; `level` midpoint subdivisions of the icosahedron.
vtkSmartPointer<vtkPolyData> make_icosphere(int level) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> g;
    g.reserve(f.size() * 4);
    for (auto [a, b, c] : f) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  vtkNew<vtkPoints> pts;
  vtkNew<vtkFloatArray> normals;
  normals->SetNumberOfComponents(3);
  normals->SetName("Normals");
  for (const auto& p : v) {
    pts->InsertNextPoint(p.x(), p.y(), p.z());
    normals->InsertNextTuple3(p.x(), p.y(), p.z());
  }
  vtkNew<vtkCellArray> polys;
  for (const auto& tri : f) {
    const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
    polys->InsertNextCell(3, ids);
  }
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  pd->GetPointData()->SetNormals(normals);
  return pd;
}

// Fragment code for vtkPointGaussianMapper: a disc shaded as a sphere lit from the viewer
// (matches the headlight used for meshes), everything outside the unit disc discarded.
constexpr const char* kSphereSplat =
    "//VTK::Color::Impl\n"
    "float dist2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);\n"
    "if (dist2 > 1.0) { discard; }\n"
    "float shade = 0.3 + 0.7 * sqrt(1.0 - dist2);\n"
    "ambientColor *= shade;\n"
    "diffuseColor *= shade;\n";

struct Box {
  Eigen::Vector3d lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity()};
  Eigen::Vector3d hi = -lo;
  void add(const Eigen::Vector3d& p, double r = 0) {
    lo = lo.cwiseMin(p - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(p + Eigen::Vector3d::Constant(r));
  }
  bool empty() const { return !(lo.x() <= hi.x()); }
};

struct CameraAxes {
  Eigen::Vector3d dir, up;
};

CameraAxes axes_for(CameraPreset preset) {
  switch (preset) {
    case CameraPreset::Side: return {{0, 1, 0}, {0, 0, 1}};
    case CameraPreset::Top: return {{0, 0, -1}, {0, 1, 0}};
    case CameraPreset::CrossSection: return {{-1, 0, 0}, {0, 0, 1}};
    case CameraPreset::Isometric: return {Eigen::Vector3d(-1, 1, -1).normalized(), {0, 0, 1}};
  }
  return {{0, 1, 0}, {0, 0, 1}};
}

vtkSmartPointer<vtkLookupTable> make_lut(ColourMap map, double lo, double hi) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  constexpr int n = 256;
  lut->SetNumberOfTableValues(n);
  lut->SetRange(lo, hi);
  for (int i = 0; i < n; ++i) {
    const Rgb c = map_colour(map, i / double(n - 1));
    lut->SetTableValue(i, c.r / 255.0, c.g / 255.0, c.b / 255.0, 1.0);
  }
  return lut;
}

vtkSmartPointer<vtkPolyData> square_symbol() {
  vtkNew<vtkPoints> pts;
  pts->InsertNextPoint(0, 0, 0);
  pts->InsertNextPoint(1, 0, 0);
  pts->InsertNextPoint(1, 1, 0);
  pts->InsertNextPoint(0, 1, 0);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  polys->InsertNextCell(4, ids);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  return pd;
}

// The spec's own checks (image size, path, section, what the colouring needs); throws
// std::invalid_argument.
void check_spec(const SnapshotSpec& spec) {
  const ParticleView& pv = spec.particles;
  validate(pv);
  for (const auto& m : spec.meshes) validate(m);
  if (spec.width < 16 || spec.height < 16 || spec.width > 16384 || spec.height > 16384)
    throw std::invalid_argument("viz::render_snapshot: image size out of range");
  if (spec.path.empty()) throw std::invalid_argument("viz::render_snapshot: no output path");
  if (spec.camera == CameraPreset::CrossSection && !(spec.section_half_width > 0))
    throw std::invalid_argument("viz::render_snapshot: section_half_width must be > 0");
  switch (spec.colour_by) {
    case ColourBy::Layer:
      if (pv.layer.empty() && !pv.position.empty())
        throw std::invalid_argument("viz::render_snapshot: ColourBy::Layer needs particles.layer");
      if (spec.layer_names.empty())
        throw std::invalid_argument("viz::render_snapshot: layer_names is empty");
      break;
    case ColourBy::Scalar:
      if (pv.scalar.empty() && !pv.position.empty())
        throw std::invalid_argument("viz::render_snapshot: ColourBy::Scalar needs particles.scalar");
      if (spec.colour_map == ColourMap::Categorical)
        throw std::invalid_argument(
            "viz::render_snapshot: ColourBy::Scalar needs a continuous colour map");
      break;
    case ColourBy::Speed:
      if (pv.velocity.empty() && !pv.position.empty())
        throw std::invalid_argument("viz::render_snapshot: ColourBy::Speed needs particles.velocity");
      if (spec.colour_map == ColourMap::Categorical)
        throw std::invalid_argument(
            "viz::render_snapshot: ColourBy::Speed needs a continuous colour map");
      break;
  }
}

// The particles drawn (all, or the cross-section's slab), the largest radius among them and the
// colour scale's range.
struct Selection {
  bool section = false;
  std::vector<std::size_t> keep;
  double rmax = 0;
  double lo = 0, hi = 1;
};

double colour_value(const SnapshotSpec& spec, std::size_t i) {
  const ParticleView& pv = spec.particles;
  switch (spec.colour_by) {
    case ColourBy::Layer: return pv.layer[i];
    case ColourBy::Scalar: return pv.scalar[i];
    case ColourBy::Speed: return pv.velocity[i].norm();
  }
  return 0;
}

Selection select_particles(const SnapshotSpec& spec) {
  const ParticleView& pv = spec.particles;
  Selection sel;
  const bool section = sel.section = spec.camera == CameraPreset::CrossSection;
  std::vector<std::size_t>& keep = sel.keep;
  keep.reserve(pv.position.size());
  double& rmax = sel.rmax;
  for (std::size_t i = 0; i < pv.position.size(); ++i) {
    if (section && !(std::abs(pv.position[i].x() - spec.section_x0) < spec.section_half_width))
      continue;
    keep.push_back(i);
    rmax = std::max(rmax, pv.radius[i]);
  }
  const std::size_t n = keep.size();

  double& lo = sel.lo;
  double& hi = sel.hi;
  if (spec.colour_by != ColourBy::Layer) {
    if (spec.scalar_range) {
      std::tie(lo, hi) = *spec.scalar_range;
    } else if (n > 0) {
      lo = std::numeric_limits<double>::infinity();
      hi = -lo;
      for (auto i : keep) {
        const double s = colour_value(spec, i);
        if (std::isfinite(s)) lo = std::min(lo, s), hi = std::max(hi, s);
      }
      if (!(lo <= hi)) lo = 0, hi = 1;
    }
    if (!(hi > lo)) hi = lo + (lo == 0 ? 1.0 : std::abs(lo) * 1e-6);
  }

  return sel;
}

// The selected particles as VTK points with their radius and colour; grows box around them.
vtkSmartPointer<vtkPolyData> particle_cloud(const SnapshotSpec& spec, const Selection& sel, Box& box) {
  const ParticleView& pv = spec.particles;
  const std::vector<std::size_t>& keep = sel.keep;
  const std::size_t n = keep.size();
  const double lo = sel.lo, hi = sel.hi;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
  vtkNew<vtkFloatArray> radius;
  radius->SetName("radius");
  radius->SetNumberOfTuples(static_cast<vtkIdType>(n));
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("colours");
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(static_cast<vtkIdType>(n));
  const int ncat = static_cast<int>(spec.layer_names.size());
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = keep[k];
    const auto& p = pv.position[i];
    pts->SetPoint(static_cast<vtkIdType>(k), p.x(), p.y(), p.z());
    radius->SetValue(static_cast<vtkIdType>(k), static_cast<float>(pv.radius[i]));
    box.add(p, pv.radius[i]);
    Rgb c;
    if (spec.colour_by == ColourBy::Layer) {
      const int L = pv.layer[i];
      c = (L >= 0 && L < ncat) ? (L < 3 ? kLayerColours[L] : category_colour(L)) : category_colour(-1);
    } else {
      c = map_colour(spec.colour_map, (colour_value(spec, i) - lo) / (hi - lo));
    }
    unsigned char* dst = colours->GetPointer(3 * static_cast<vtkIdType>(k));
    dst[0] = c.r, dst[1] = c.g, dst[2] = c.b;
  }
  auto cloud = vtkSmartPointer<vtkPolyData>::New();
  cloud->SetPoints(pts);
  cloud->GetPointData()->AddArray(radius);
  cloud->GetPointData()->SetScalars(colours);

  return cloud;
}

// The particles' actor: sphere glyphs or splats (mode resolved).
vtkSmartPointer<vtkActor> particle_actor(const SnapshotSpec& spec, vtkPolyData* cloud, GlyphMode mode) {
  auto particles = vtkSmartPointer<vtkActor>::New();
  vtkSmartPointer<vtkMapper> pmapper;
  if (mode == GlyphMode::Spheres) {
    auto gm = vtkSmartPointer<vtkGlyph3DMapper>::New();
    gm->SetInputData(cloud);
    gm->SetSourceData(make_icosphere(std::clamp(spec.sphere_subdivisions, 0, 4)));
    gm->SetScaleArray("radius");
    gm->SetScaleModeToScaleByMagnitude();
    gm->SetScaleFactor(1.0);
    gm->OrientOff();
    pmapper = gm;
  } else {
    auto sm = vtkSmartPointer<vtkPointGaussianMapper>::New();
    sm->SetInputData(cloud);
    sm->SetScaleArray("radius");
    sm->SetScaleFactor(1.0);
    sm->SetSplatShaderCode(kSphereSplat);
    sm->EmissiveOff();
    pmapper = sm;
  }
  pmapper->SetColorModeToDirectScalars();
  pmapper->SetScalarModeToUsePointData();
  pmapper->ScalarVisibilityOn();
  particles->SetMapper(pmapper);
  particles->GetProperty()->SetAmbient(0.15);
  particles->GetProperty()->SetDiffuse(0.85);
  particles->GetProperty()->SetSpecular(0.0);

  return particles;
}

// The tool meshes, in their poses; grows box by their vertices (within the section's slab).
void add_meshes(const SnapshotSpec& spec, bool section, vtkRenderer* ren, Box& box) {
  for (const auto& m : spec.meshes) {
    vtkNew<vtkPoints> mp;
    for (const auto& v : m.vertices) {
      const Eigen::Vector3d w = m.pose * v;
      mp->InsertNextPoint(w.x(), w.y(), w.z());
      if (!section || std::abs(w.x() - spec.section_x0) < spec.section_half_width) box.add(w);
    }
    vtkNew<vtkCellArray> tris;
    for (const auto& t : m.triangles) {
      const vtkIdType ids[3] = {t[0], t[1], t[2]};
      tris->InsertNextCell(3, ids);
    }
    vtkNew<vtkPolyData> mesh;
    mesh->SetPoints(mp);
    mesh->SetPolys(tris);
    vtkNew<vtkPolyDataMapper> mm;
    mm->SetInputData(mesh);
    mm->ScalarVisibilityOff();
    vtkNew<vtkActor> ma;
    ma->SetMapper(mm);
    ma->GetProperty()->SetColor(kToolGrey.r / 255.0, kToolGrey.g / 255.0, kToolGrey.b / 255.0);
    ma->GetProperty()->SetOpacity(1.0);
    ma->GetProperty()->SetAmbient(0.2);
    ma->GetProperty()->SetDiffuse(0.8);
    ma->GetProperty()->BackfaceCullingOff();
    ren->AddActor(ma);
  }

}

// The orthographic camera framing box (or the spec's frame) with room for title and legend.
void place_camera(const SnapshotSpec& spec, const Selection& sel, Box box, vtkRenderer* ren) {
  const bool section = sel.section;
  const double rmax = sel.rmax;
  if (spec.frame) {
    const auto& f = *spec.frame;
    box = Box{};
    box.add({f[0], f[2], f[4]});
    box.add({f[1], f[3], f[5]});
  } else if (section && !box.empty()) {
    // The section slab's own x extent, whatever the meshes span.
    box.lo.x() = std::max(box.lo.x(), spec.section_x0 - spec.section_half_width - rmax);
    box.hi.x() = std::min(box.hi.x(), spec.section_x0 + spec.section_half_width + rmax);
  }
  if (box.empty()) {
    box = Box{};
    box.add({-1, -1, -1});
    box.add({1, 1, 1});
  }
  const auto [dir, up_hint] = axes_for(spec.camera);
  // VTK orthogonalises the view-up against the view direction; frame with the same axes.
  const Eigen::Vector3d up = (up_hint - up_hint.dot(dir) * dir).normalized();
  const Eigen::Vector3d right = dir.cross(up).normalized();
  const Eigen::Vector3d centre = 0.5 * (box.lo + box.hi);
  double hw = 0, hh = 0, hd = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? box.hi.x() : box.lo.x(), (c & 2) ? box.hi.y() : box.lo.y(),
                                 (c & 4) ? box.hi.z() : box.lo.z());
    const Eigen::Vector3d d = corner - centre;
    hw = std::max(hw, std::abs(d.dot(right)));
    hh = std::max(hh, std::abs(d.dot(up)));
    hd = std::max(hd, std::abs(d.dot(dir)));
  }
  const double aspect = double(spec.width) / spec.height;
  // Leave room for the title (top) and the legend / scalar bar (right).
  const bool titled = !spec.title.empty();
  const double scale = std::max({hh * (titled ? 1.2 : 1.1), hw / aspect * 1.25, 1e-6});
  const double dist = 4.0 * (hd + scale) + 1e-3;
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  const Eigen::Vector3d eye = centre - dist * dir;
  // Shift the view left a little so the legend on the right does not cover the bed.
  // With a title, shift it up a little too, so the title sits above the bed.
  const Eigen::Vector3d focus =
      centre + right * (0.08 * scale * aspect) + up * (titled ? 0.07 * scale : 0.0);
  cam->SetFocalPoint(focus.x(), focus.y(), focus.z());
  const Eigen::Vector3d eye2 = eye + (focus - centre);
  cam->SetPosition(eye2.x(), eye2.y(), eye2.z());
  cam->SetViewUp(up.x(), up.y(), up.z());
  cam->SetParallelScale(scale);
  if (section) {
    // Depth of a point is dist − (x − x0): keep the slab (meshes are cut by these planes).
    const double w = spec.section_half_width + rmax;
    const double near_d = dist - (spec.section_x0 + w - centre.x());
    const double far_d = dist + (centre.x() - (spec.section_x0 - w));
    cam->SetClippingRange(std::max(near_d, 1e-6), far_d);
  } else {
    cam->SetClippingRange(std::max(dist - 1.5 * hd - 1e-3, 1e-6), dist + 1.5 * hd + 1e-3);
  }

}

// Title and the layer legend or the scalar bar.
void add_annotations(const SnapshotSpec& spec, const Selection& sel, vtkRenderer* ren) {
  const ParticleView& pv = spec.particles;
  const int ncat = static_cast<int>(spec.layer_names.size());
  const double lo = sel.lo, hi = sel.hi;
  const Rgb ink = detail::text_colour_for(spec.background);
  const int font = std::max(10, spec.height / 36);
  auto title = vtkSmartPointer<vtkTextActor>::New();
  if (!spec.title.empty()) {
    title->SetInput(spec.title.c_str());
    title->SetTextScaleModeToNone();
    auto* tp = title->GetTextProperty();
    tp->SetFontSize(std::max(12, spec.height / 28));
    tp->SetJustificationToCentered();
    tp->SetVerticalJustificationToTop();
    detail::apply_font(tp, true);
    detail::set_colour(tp, ink);
    title->SetDisplayPosition(spec.width / 2, spec.height - spec.height / 60);
    ren->AddActor2D(title);
  }
  auto legend = vtkSmartPointer<vtkLegendBoxActor>::New();
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  vtkSmartPointer<vtkLookupTable> lut;
  if (spec.colour_by == ColourBy::Layer) {
    auto symbol = square_symbol();
    legend->SetNumberOfEntries(ncat);
    for (int i = 0; i < ncat; ++i) {
      const Rgb c = i < 3 ? kLayerColours[i] : category_colour(i);
      double rgb[3] = {c.r / 255.0, c.g / 255.0, c.b / 255.0};
      legend->SetEntry(i, symbol, spec.layer_names[i].c_str(), rgb);
    }
    legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    const double entry_h = 1.6 * font / spec.height;
    const double box_h = entry_h * ncat + 0.02;
    std::size_t longest = 0;
    for (const auto& s : spec.layer_names) longest = std::max(longest, s.size());
    const double box_w = std::min(0.3, (0.75 * font * (longest + 4)) / spec.width);
    legend->GetPositionCoordinate()->SetValue(0.985 - box_w, 0.88 - box_h);
    legend->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
    legend->GetPosition2Coordinate()->SetValue(box_w, box_h);
    legend->BorderOn();
    legend->GetProperty()->SetColor(ink.r / 255.0, ink.g / 255.0, ink.b / 255.0);
    legend->UseBackgroundOn();
    legend->SetBackgroundColor(spec.background.r / 255.0, spec.background.g / 255.0,
                               spec.background.b / 255.0);
    legend->GetEntryTextProperty()->SetFontSize(font);
    detail::apply_font(legend->GetEntryTextProperty());
    detail::set_colour(legend->GetEntryTextProperty(), ink);
    ren->AddActor2D(legend);
  } else {
    lut = make_lut(spec.colour_map, lo, hi);
    std::string bar_title = spec.scalar_title;
    if (bar_title.empty())
      bar_title = spec.colour_by == ColourBy::Speed ? "speed [m/s]" : pv.scalar_name;
    bar->SetLookupTable(lut);
    bar->SetTitle(bar_title.c_str());
    bar->SetNumberOfLabels(5);
    bar->SetLabelFormat("%-#6.3g");
    bar->SetOrientationToVertical();
    bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    bar->GetPositionCoordinate()->SetValue(0.88, 0.12);
    bar->SetWidth(0.10);
    bar->SetHeight(0.70);
    bar->UnconstrainedFontSizeOn();
    bar->GetTitleTextProperty()->SetFontSize(font);
    bar->GetLabelTextProperty()->SetFontSize(font * 5 / 6);
    detail::apply_font(bar->GetTitleTextProperty(), true);
    detail::apply_font(bar->GetLabelTextProperty());
    detail::set_colour(bar->GetTitleTextProperty(), ink);
    detail::set_colour(bar->GetLabelTextProperty(), ink);
    bar->GetLabelTextProperty()->ItalicOff();
    bar->GetTitleTextProperty()->ItalicOff();
    ren->AddActor2D(bar);
  }

}

// Renders offscreen and writes the PNG.
void render_png(const SnapshotSpec& spec, vtkRenderer* ren) {
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(spec.width, spec.height);
  window->AddRenderer(ren);
  window->Render();
  detail::write_window_png(window, spec.path);
  window->Finalize();

}

}  // namespace

SnapshotResult render_snapshot(const SnapshotSpec& spec) {
  const auto t0 = Clock::now();
  check_spec(spec);
  require_display();
  const Selection sel = select_particles(spec);
  const std::size_t n = sel.keep.size();
  Box box;
  vtkSmartPointer<vtkPolyData> cloud = particle_cloud(spec, sel, box);
  GlyphMode mode = spec.glyphs;
  if (mode == GlyphMode::Auto) mode = n <= kAutoSphereLimit ? GlyphMode::Spheres : GlyphMode::Splats;

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(spec.background.r / 255.0, spec.background.g / 255.0,
                     spec.background.b / 255.0);
  vtkSmartPointer<vtkActor> particles = particle_actor(spec, cloud, mode);
  if (n > 0) ren->AddActor(particles);
  add_meshes(spec, sel.section, ren, box);
  place_camera(spec, sel, box, ren);
  add_annotations(spec, sel, ren);
  render_png(spec, ren);

  SnapshotResult r;
  r.particles_drawn = n;
  r.glyphs_used = mode;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace viz
