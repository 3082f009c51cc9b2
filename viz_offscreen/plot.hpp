#pragma once
// Line plots written as PNG through VTK charts (vtkChartXY in an offscreen vtkContextView).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "viz_offscreen/colour.hpp"

namespace viz {

struct PlotSeries {
  std::string name;  ///< legend label
  std::vector<double> x, y;
};

/// A labelled straight line across the whole plot: Horizontal at y = value (e.g. ridge height),
/// Vertical at x = value (e.g. the trench edges).
struct Marker {
  enum class Orientation { Horizontal, Vertical };
  Orientation orientation = Orientation::Horizontal;
  double value = 0.0;
  std::string label;           ///< written beside the line and in the legend
  std::optional<Rgb> colour;   ///< default: a dark marker palette
};

struct PlotSpec {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  std::vector<PlotSeries> series;
  /// x-range drawn as a translucent band with edge lines (e.g. the data-collection zone).
  std::optional<std::pair<double, double>> shaded_x;
  std::string shaded_label = "data-collection zone";
  std::vector<Marker> markers;
  /// Axis ranges; default: the data (and band, markers) with a small margin.
  std::optional<std::pair<double, double>> x_range, y_range;
  int width = 1200;
  int height = 700;
  std::filesystem::path path;  ///< PNG written to a temporary name, then renamed into place
};

/// Renders the plot offscreen and writes spec.path. Throws DisplayError without an X server,
/// std::invalid_argument for inconsistent input (x and y of different lengths, bad size).
void render_plot(const PlotSpec& spec);

}  // namespace viz
