#include "viz_offscreen/png_stats.hpp"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <unordered_set>

namespace viz {
namespace {

struct Image {
  int w = 0, h = 0, nc = 0;
  vtkSmartPointer<vtkImageData> data;
  const unsigned char* px = nullptr;
  Rgb at(std::size_t i) const {
    const unsigned char* p = px + i * nc;
    if (nc < 3) return {p[0], p[0], p[0]};
    return {p[0], p[1], p[2]};
  }
};

Image read_png(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("viz::png_stats: no such file " + path.string());
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(path.c_str()))
    throw std::runtime_error("viz::png_stats: not a PNG file " + path.string());
  reader->SetFileName(path.c_str());
  reader->Update();
  Image im;
  im.data = reader->GetOutput();
  int dims[3];
  im.data->GetDimensions(dims);
  im.w = dims[0];
  im.h = dims[1];
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(im.data->GetPointData()->GetScalars());
  if (!scalars || im.w <= 0 || im.h <= 0)
    throw std::runtime_error("viz::png_stats: cannot read 8-bit pixels from " + path.string());
  im.nc = scalars->GetNumberOfComponents();
  im.px = scalars->GetPointer(0);
  return im;
}

}  // namespace

PngStats png_stats(const std::filesystem::path& path, std::optional<Rgb> background) {
  const Image im = read_png(path);
  PngStats s;
  s.width = im.w;
  s.height = im.h;
  s.components = im.nc;
  s.background = background ? *background : im.at(0);  // VTK image row 0 is the bottom row
  const std::size_t n = std::size_t(im.w) * im.h;
  std::unordered_set<std::uint32_t> seen;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Rgb c = im.at(i);
    seen.insert((std::uint32_t(c.r) << 16) | (std::uint32_t(c.g) << 8) | c.b);
    if (!(c == s.background)) ++differ;
  }
  s.distinct_colours = seen.size();
  s.non_background_fraction = double(differ) / double(n);
  return s;
}

std::size_t png_count_near(const std::filesystem::path& path, Rgb colour, int tolerance,
                           std::optional<PixelRect> region) {
  const Image im = read_png(path);
  PixelRect r = region ? *region : PixelRect{0, 0, im.w, im.h};
  const int xa = std::max(r.x, 0), xb = std::min(r.x + r.width, im.w);
  const int ya = std::max(r.y, 0), yb = std::min(r.y + r.height, im.h);
  std::size_t count = 0;
  for (int yi = ya; yi < yb; ++yi)
    for (int xi = xa; xi < xb; ++xi) {
    // VTK stores the bottom row first; the region is given from the top.
    const Rgb c = im.at(std::size_t(im.h - 1 - yi) * im.w + xi);
    if (std::abs(int(c.r) - colour.r) <= tolerance && std::abs(int(c.g) - colour.g) <= tolerance &&
        std::abs(int(c.b) - colour.b) <= tolerance)
      ++count;
    }
  return count;
}

}  // namespace viz
