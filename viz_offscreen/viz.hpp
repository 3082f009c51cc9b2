#pragma once
// viz_offscreen: everything, in one include.
#include "viz_offscreen/colour.hpp"
#include "viz_offscreen/contour.hpp"
#include "viz_offscreen/display.hpp"
#include "viz_offscreen/paraview.hpp"
#include "viz_offscreen/plot.hpp"
#include "viz_offscreen/png_stats.hpp"
#include "viz_offscreen/snapshot.hpp"
#include "viz_offscreen/views.hpp"
