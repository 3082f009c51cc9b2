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
  PlotSeries(std::string name_ = {}, std::vector<double> x_ = {}, std::vector<double> y_ = {})
      : name(std::move(name_)), x(std::move(x_)), y(std::move(y_)) {}
  std::string name;  ///< legend label (empty: not in the legend)
  std::vector<double> x, y;
  /// Line: a polyline through the points; Points: markers only; Segments: pairs of points
  /// (0-1, 2-3, ...) as separate segments (contour lines, error bars).
  enum class Style { Line, Points, Segments };
  Style style = Style::Line;
  std::optional<Rgb> colour;   ///< default: the series palette
  float width = 2.0f;          ///< line width, or marker size for Points (x 4)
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
  /// Named ticks on the x axis in place of numbers (e.g. the layers at x = 1, 2, 3).
  std::vector<std::pair<double, std::string>> x_ticks;
  /// Axis ranges; default: the data (and band, markers) with a small margin.
  std::optional<std::pair<double, double>> x_range, y_range;
  int width = 1200;
  int height = 700;
  std::filesystem::path path;  ///< PNG written to a temporary name, then renamed into place
};

/// Renders the plot offscreen and writes spec.path. Throws DisplayError without an X server,
/// std::invalid_argument for inconsistent input (x and y of different lengths, bad size).
void render_plot(const PlotSpec& spec);

/// A bar chart: one bar per category (several series side by side), categories named on the x
/// axis, horizontal markers (e.g. a significance threshold).
struct BarSeries {
  std::string name;
  std::vector<double> values;   ///< one per category
  std::optional<Rgb> colour;
};
struct BarSpec {
  std::string title, ylabel;
  std::vector<std::string> categories;
  std::vector<BarSeries> series;
  std::vector<Marker> markers;  ///< horizontal ones only
  std::optional<std::pair<double, double>> y_range;   ///< default: 0 (or the lowest bar) to the highest, with a margin
  int width = 1200;
  int height = 700;
  std::filesystem::path path;
};

/// Renders the bar chart offscreen into spec.path. Throws DisplayError without an X server,
/// std::invalid_argument for inconsistent input (a series without one value per category, a
/// vertical marker, no categories).
void render_bar_chart(const BarSpec& spec);

}  // namespace viz
