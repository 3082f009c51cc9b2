#pragma once
// Internal helpers shared by the snapshot and plot renderers.
#include <filesystem>

#include "viz_offscreen/colour.hpp"

class vtkRenderWindow;
class vtkTextProperty;

namespace viz::detail {

/// Renders `window` (already Render()ed by the caller) into a PNG, atomically.
void write_window_png(vtkRenderWindow* window, const std::filesystem::path& path);

/// Black or white, whichever reads better on `background`.
Rgb text_colour_for(Rgb background);

void set_colour(vtkTextProperty* tp, Rgb c);

}  // namespace viz::detail
