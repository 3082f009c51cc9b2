#pragma once
// Contour lines of a function of two variables by marching squares, as line segments for
// render_plot's Segments style (response-surface contour plots of the calibration report).
// Plain C++: no VTK.
#include <functional>
#include <vector>

namespace viz {

/// The segments of the level set f(x, y) = level on [x0, x1] x [y0, y1], sampled on nx x ny
/// cells: x and y hold the end points pairwise (segment i is points 2i and 2i + 1). Crossings are
/// placed by linear interpolation along the cell edges; a saddle cell (the four corners
/// alternating about the level) is resolved by the value at its centre. Throws
/// std::invalid_argument for an empty range or fewer than 1 x 1 cells.
struct ContourSegments {
  std::vector<double> x, y;
  std::size_t size() const { return x.size() / 2; }
};
ContourSegments contour_segments(const std::function<double(double, double)>& f, double x0, double x1, double y0,
                                 double y1, int nx, int ny, double level);

}  // namespace viz
