#pragma once
// Statistics of a PNG image, used by tests (and end-to-end checks) to tell a real picture from a
// blank one.
#include <cstddef>
#include <filesystem>
#include <optional>

#include "viz_offscreen/colour.hpp"

namespace viz {

struct PngStats {
  int width = 0;
  int height = 0;
  int components = 0;                ///< 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA (alpha ignored)
  std::size_t distinct_colours = 0;  ///< distinct RGB triples
  Rgb background;                    ///< the one compared against
  double non_background_fraction = 0.0;  ///< pixels whose RGB differs from `background`
};

/// Reads `path` with vtkPNGReader. `background` defaults to the colour of the bottom-left pixel.
/// Throws std::runtime_error if the file is missing or not a readable PNG.
PngStats png_stats(const std::filesystem::path& path, std::optional<Rgb> background = {});

/// A pixel rectangle, origin at the top-left corner of the image, y downwards (as image viewers
/// show it). Clipped to the image.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

/// Number of pixels (inside `region`, default the whole image) whose RGB is within `tolerance`
/// (largest channel difference) of `colour`.
std::size_t png_count_near(const std::filesystem::path& path, Rgb colour, int tolerance,
                           std::optional<PixelRect> region = {});

}  // namespace viz
