#pragma once
// Parametric trenching shovel: a V-shaped (arrowhead) share whose two halves are the wings, and
// a vertical shank plate rising from the share through the soil surface.
//
// Tool frame (DESIGN.md §5 trench frame when mounted at working depth): x forward (direction of
// travel), y across (left positive), z up; the origin is on the original soil surface straight
// above the share tip, so the tip edge's lowest point is at (0, 0, −depth).
//
// Plan view (x forward to the right, y up the page); sketch and numbers in meshes/README.md:
//
//   RC__FC                           TIP (0, 0)          FC, RC  front/rear corners of the wing
//    \     ‾‾‾---___                                            tips, y = ±width/2
//  BC >  |__shank__>N   ‾‾--- TIP                         BC     back of the share, centre line
//    /      ___---‾‾‾                                     N      shank nose, x = −shank_offset
//   RC'‾‾FC'
//
// Each wing's upper surface is one plane through the tip rising backwards at the rake angle
// along the centre line (dz/d(−x) = tan rake) and falling outwards at the wing tilt angle
// (dz/d|y| = −tan tilt), so the wings meet in a ridge on the centre line and their normals lean
// forward and outward: soil is lifted and thrown to both sides. The lower surface of each wing
// is a plane at edge_thickness below the upper one along the leading edge, the plate thickening
// linearly away from the leading edge to `thickness` at the back of the centre line (clearance
// under the cutting edge). The shank is a vertical plate of shank_thickness with a wedge nose,
// standing on the share's upper surface from x = −shank_offset back to x = −(shank_offset +
// shank_length), up to z = shank_top.
#include "tool/mesh.hpp"

#include <string>

namespace tool {

struct ShovelParams {
  double width = 0.245;           ///< m, across the wing tips
  double depth = 0.18;            ///< m, working depth of the tip below the soil surface
  double rake_deg = 30.0;         ///< share rake along the centre line, to the horizontal
  double sweep_deg = 45.0;        ///< leading edge to the travel direction (half the V angle)
  double wing_tilt_deg = 15.0;    ///< wing surfaces fall outwards by this angle
  double share_length = 0.15;     ///< m, tip to the back of the share on the centre line
  double wing_chord = 0.05;       ///< m, length of the wing tip edge along x
  double thickness = 0.012;       ///< m, plate thickness at the back of the centre line
  double edge_thickness = 0.003;  ///< m, thickness at the leading (cutting) edge
  double shank_thickness = 0.020; ///< m
  double shank_offset = 0.04;     ///< m, tip to the shank nose
  double shank_length = 0.10;     ///< m, shank nose to shank back
  double shank_nose = 0.025;      ///< m, length of the shank's wedge-shaped nose
  double shank_top = 0.25;        ///< m, z of the shank's top above the soil surface
  int subdivisions = 4;           ///< each planar facet triangle split into n² triangles
};

/// Checks the parameters (throws std::invalid_argument naming the offending one).
void check(const ShovelParams& p);

/// Builds the shovel: closed, watertight, outward-oriented, in metres, in the tool frame.
TriangleMesh make_shovel(const ShovelParams& p = {});

/// The parameters as "name = value" lines (for file headers and the README).
std::string describe(const ShovelParams& p);

}  // namespace tool
