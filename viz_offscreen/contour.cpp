#include "viz_offscreen/contour.hpp"

#include <cmath>
#include <stdexcept>

namespace viz {

ContourSegments contour_segments(const std::function<double(double, double)>& f, double x0, double x1, double y0,
                                 double y1, int nx, int ny, double level) {
  if (!(x1 > x0) || !(y1 > y0) || !std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1))
    throw std::invalid_argument("viz::contour_segments: empty or non-finite range");
  if (nx < 1 || ny < 1) throw std::invalid_argument("viz::contour_segments: needs at least 1 x 1 cells");
  const double dx = (x1 - x0) / nx, dy = (y1 - y0) / ny;
  std::vector<double> v(static_cast<std::size_t>((nx + 1) * (ny + 1)));
  auto at = [&](int i, int j) -> double& { return v[static_cast<std::size_t>(j * (nx + 1) + i)]; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) at(i, j) = f(x0 + i * dx, y0 + j * dy) - level;
  ContourSegments out;
  // Corners of a cell counter-clockwise from the lower left: 0 (i, j), 1 (i+1, j), 2 (i+1, j+1),
  // 3 (i, j+1); edge e joins corner e and corner (e + 1) % 4.
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double c[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      const double cx[4] = {x0 + i * dx, x0 + (i + 1) * dx, x0 + (i + 1) * dx, x0 + i * dx};
      const double cy[4] = {y0 + j * dy, y0 + j * dy, y0 + (j + 1) * dy, y0 + (j + 1) * dy};
      bool finite = true;
      for (double q : c) finite = finite && std::isfinite(q);
      if (!finite) continue;
      auto above = [&](int k) { return c[k] >= 0; };
      std::vector<int> edges;   // edges whose ends lie on opposite sides, in order
      for (int e = 0; e < 4; ++e)
        if (above(e) != above((e + 1) % 4)) edges.push_back(e);
      auto point = [&](int e, double& px, double& py) {
        const int a = e, b = (e + 1) % 4;
        const double t = c[a] / (c[a] - c[b]);
        px = cx[a] + t * (cx[b] - cx[a]);
        py = cy[a] + t * (cy[b] - cy[a]);
      };
      auto add = [&](int ea, int eb) {
        double ax, ay, bx, by;
        point(ea, ax, ay);
        point(eb, bx, by);
        out.x.push_back(ax), out.y.push_back(ay), out.x.push_back(bx), out.y.push_back(by);
      };
      if (edges.size() == 2) add(edges[0], edges[1]);
      else if (edges.size() == 4) {
        // saddle: corners 0 and 2 on one side, 1 and 3 on the other; the centre decides which
        // pair of corners the level separates from the rest
        const double centre = f(x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dy) - level;
        if ((centre >= 0) == above(0)) add(0, 1), add(2, 3);   // corners 0, 2 joined through the centre: cut off 1 and 3
        else add(3, 0), add(1, 2);                                  // cut off 0 and 2
      }
    }
  return out;
}

}  // namespace viz
