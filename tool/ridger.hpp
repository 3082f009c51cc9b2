#pragma once
// Parametric trenching shovel of the ridger (double-mouldboard furrow opener) kind: a pointed
// share whose two wings are tall faces standing on the cutting edges and rising through the
// soil surface, so that the whole cross-section of the trench, 245 mm wide and 180 mm deep, is
// lifted and pushed out to both sides. This is the default shovel (meshes/shovel_default.stl);
// the flat winged share of tool/shovel.hpp, whose soil falls back behind it, is kept as
// meshes/share_v.stl.
//
// Tool frame as in tool/shovel.hpp: x forward, y left, z up, origin on the original soil
// surface straight above the tip, the tip at (0, 0, −depth).
//
// The body is the convex polyhedron cut by seven planes (sketch in meshes/README.md):
//   bottom   z ≥ −depth                       (the share's sole; the cutting edges lie in it)
//   top      z ≤ top                          (above the surface: soil cannot pass over it)
//   wings    each a plane through one cutting edge, the edge swept back at `sweep_deg` to
//            the travel direction from the tip to the wing tip at |y| = width/2; the two
//            meet in the shin on the centre line, which rises backwards from the tip at the
//            rake `rake_deg`; across its cutting edge each wing then rises at the face angle
//            atan(tan rake / sin sweep) (39.2° for the defaults)
//   sides    |y| ≤ width/2                    (the trench walls are cut to the tool's width)
//   back     x ≥ −length, length = the x where a wing reaches the top at the side + tail.
// A wing's outward normal leans forward, outward and up: soil is lifted and thrown sideways.
#include "tool/mesh.hpp"

#include <string>

namespace tool {

struct RidgerParams {
  double width = 0.245;     ///< m, across the wing tips (the trench width it cuts)
  double depth = 0.18;      ///< m, working depth of the tip below the soil surface
  double rake_deg = 30.0;   ///< rake of the shin (the wings' meeting line) to the horizontal
  double sweep_deg = 45.0;  ///< cutting edge to the travel direction (half the V angle)
  double top = 0.08;        ///< m, z of the top face above the original soil surface
  double tail = 0.06;       ///< m, straight side walls behind the wings' top corners
  int subdivisions = 4;     ///< each facet triangle split into n² triangles
};

/// Checks the parameters (throws std::invalid_argument naming the offending one).
void check(const RidgerParams& p);

/// Slope of each wing face across its cutting edge, degrees: atan(tan rake / sin sweep).
double face_deg(const RidgerParams& p);

/// Length of the body along x, tip to back, m.
double ridger_length(const RidgerParams& p);

/// Builds the ridger: closed, watertight, outward-oriented, convex, in metres, tool frame.
TriangleMesh make_ridger(const RidgerParams& p = {});

/// The parameters (and the derived rake and length) as "name = value" lines.
std::string describe(const RidgerParams& p);

}  // namespace tool
