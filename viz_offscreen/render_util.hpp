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

/// Uses DejaVu Sans (Debian's fonts-dejavu-core) when installed: VTK 9.1's embedded Arial draws
/// '[' and ']' as '(' and ')', which would turn "z [m]" into "z (m)". Falls back to the embedded
/// font when the file is missing.
void apply_font(vtkTextProperty* tp, bool bold = false);

}  // namespace viz::detail
