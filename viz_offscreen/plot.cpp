#include "viz_offscreen/plot.hpp"

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlotArea.h>
#include <vtkPlotBar.h>
#include <vtkPlotPoints.h>
#include <vtkStringArray.h>
#include <vtkPlotLine.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "viz_offscreen/display.hpp"
#include "viz_offscreen/render_util.hpp"

namespace viz {
namespace {

// Tableau 10 for series; darker tones for markers.
constexpr Rgb kSeries[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                           {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                           {188, 189, 34},  {23, 190, 207}};
constexpr Rgb kMarkers[] = {{40, 40, 40}, {170, 0, 60}, {0, 90, 50}, {90, 50, 140}};
constexpr Rgb kBand{255, 190, 60};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  std::pair<double, double> padded(double frac) const {
    if (empty()) return {0.0, 1.0};
    double span = hi - lo;
    if (span <= 0) span = std::max(std::abs(lo), 1.0) * 0.1;
    return {lo - frac * span, hi + frac * span};
  }
};

vtkSmartPointer<vtkTable> make_table(const std::vector<std::pair<const char*, std::vector<double>>>& cols) {
  auto table = vtkSmartPointer<vtkTable>::New();
  for (const auto& [name, values] : cols) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
    table->AddColumn(a);
  }
  return table;
}

vtkPlotLine* add_line(vtkChartXY* chart, vtkTable* table, Rgb c, float width,
                      const std::string& label, bool in_legend, int pen = vtkPen::SOLID_LINE) {
  auto* line = vtkPlotLine::SafeDownCast(chart->AddPlot(vtkChart::LINE));
  line->SetInputData(table, 0, 1);
  line->SetColor(c.r, c.g, c.b, 255);
  line->SetWidth(width);
  line->GetPen()->SetLineType(pen);
  line->SetLabel(label);
  line->SetLegendVisibility(in_legend);
  line->SetMarkerStyle(vtkPlotPoints::NONE);
  return line;
}

// An offscreen white context view holding one titled XY chart, fonts scaled to the height.
struct ChartView {
  vtkNew<vtkContextView> view;
  vtkNew<vtkChartXY> chart;
  int font;
  ChartView(int width, int height, const std::string& title) : font(std::max(10, height / 45)) {
    view->GetRenderWindow()->SetOffScreenRendering(1);
    view->GetRenderWindow()->SetMultiSamples(0);
    view->GetRenderWindow()->SetSize(width, height);
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    view->GetScene()->AddItem(chart);
    chart->SetTitle(title);
    chart->GetTitleProperties()->SetFontSize(font + 4);
    detail::apply_font(chart->GetTitleProperties(), true);
    detail::apply_font(chart->GetLegend()->GetLabelProperties());
    chart->GetLegend()->GetLabelProperties()->SetFontSize(font);
  }
  // Fixed axis ranges with titled, DejaVu-labelled axes; named ticks in place of numbers on x.
  void fixed_axes(const std::string& xlabel, const std::string& ylabel, double x0, double x1, double y0, double y1,
                  const std::vector<std::pair<double, std::string>>& x_ticks) {
    auto* bottom = chart->GetAxis(vtkAxis::BOTTOM);
    auto* left = chart->GetAxis(vtkAxis::LEFT);
    bottom->SetTitle(xlabel);
    left->SetTitle(ylabel);
    for (auto* axis : {bottom, left}) {
      axis->SetBehavior(vtkAxis::FIXED);
      axis->GetTitleProperties()->SetFontSize(font + 1);
      axis->GetLabelProperties()->SetFontSize(font);
      detail::apply_font(axis->GetTitleProperties(), true);
      detail::apply_font(axis->GetLabelProperties());
    }
    bottom->SetRange(x0, x1);
    left->SetRange(y0, y1);
    if (!x_ticks.empty()) {
      vtkNew<vtkDoubleArray> pos;
      vtkNew<vtkStringArray> names;
      for (const auto& [x, name] : x_ticks) pos->InsertNextValue(x), names->InsertNextValue(name);
      bottom->SetCustomTickPositions(pos, names);
    }
  }
};

}  // namespace

void render_plot(const PlotSpec& spec) {
  if (spec.width < 64 || spec.height < 64 || spec.width > 16384 || spec.height > 16384)
    throw std::invalid_argument("viz::render_plot: image size out of range");
  if (spec.path.empty()) throw std::invalid_argument("viz::render_plot: no output path");
  for (const auto& s : spec.series)
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("viz::render_plot: series '" + s.name + "' has " +
                                  std::to_string(s.x.size()) + " x and " +
                                  std::to_string(s.y.size()) + " y values");
  if (spec.shaded_x && !(spec.shaded_x->first < spec.shaded_x->second))
    throw std::invalid_argument("viz::render_plot: shaded_x must be an increasing pair");
  require_display();

  // --- axis ranges ------------------------------------------------------------------------
  Range rx, ry;
  for (const auto& s : spec.series) {
    for (double v : s.x) rx.add(v);
    for (double v : s.y) ry.add(v);
  }
  if (spec.shaded_x) rx.add(spec.shaded_x->first), rx.add(spec.shaded_x->second);
  for (const auto& m : spec.markers)
    (m.orientation == Marker::Orientation::Vertical ? rx : ry).add(m.value);
  const auto [x0, x1] = spec.x_range ? *spec.x_range : rx.padded(0.02);
  const auto [y0, y1] = spec.y_range ? *spec.y_range : ry.padded(0.08);
  if (!(x1 > x0) || !(y1 > y0)) throw std::invalid_argument("viz::render_plot: empty axis range");

  ChartView cv(spec.width, spec.height, spec.title);
  vtkContextView* view = cv.view;
  vtkChartXY* chart = cv.chart;
  const int font = cv.font;
  chart->SetShowLegend(true);
  chart->SetAutoAxes(false);
  {
    // Put the legend in the corner where it hides the fewest data: sample every series densely
    // and count the samples under a legend-sized box in each corner (ties: top right).
    std::size_t entries = spec.series.size() + (spec.shaded_x ? 1 : 0);
    std::size_t longest = spec.shaded_label.size();
    for (const auto& s : spec.series) longest = std::max(longest, s.name.size());
    for (const auto& m : spec.markers)
      if (!m.label.empty()) ++entries, longest = std::max(longest, m.label.size());
    const double plot_w = 0.85 * spec.width, plot_h = 0.80 * spec.height;
    const double bw = std::min(0.6, (0.6 * font * (longest + 6)) / plot_w);
    const double bh = std::min(0.9, (entries * (font + 6.0) + 10.0) / plot_h);
    std::array<std::size_t, 4> hidden{};  // TR, TL, BR, BL
    auto count = [&](double x, double y) {
      const double u = (x - x0) / (x1 - x0), v = (y - y0) / (y1 - y0);
      const bool top = v > 1 - bh, bottom = v < bh, rightc = u > 1 - bw, leftc = u < bw;
      if (top && rightc) ++hidden[0];
      if (top && leftc) ++hidden[1];
      if (bottom && rightc) ++hidden[2];
      if (bottom && leftc) ++hidden[3];
    };
    for (const auto& s : spec.series)
      for (std::size_t i = 0; i + 1 < s.x.size(); ++i)
        for (int k = 0; k < 8; ++k) {
          const double f = k / 8.0;
          count(s.x[i] + f * (s.x[i + 1] - s.x[i]), s.y[i] + f * (s.y[i + 1] - s.y[i]));
        }
    for (const auto& s : spec.series)
      if (!s.x.empty()) count(s.x.back(), s.y.back());
    const auto best = std::min_element(hidden.begin(), hidden.end()) - hidden.begin();
    chart->GetLegend()->SetHorizontalAlignment(best % 2 == 0 ? vtkChartLegend::RIGHT
                                                             : vtkChartLegend::LEFT);
    chart->GetLegend()->SetVerticalAlignment(best < 2 ? vtkChartLegend::TOP
                                                      : vtkChartLegend::BOTTOM);
  }

  // Band first, so lines are drawn over it.
  if (spec.shaded_x) {
    const auto [a, b] = *spec.shaded_x;
    // vtkPlotArea (VTK 9.1) fills nothing for a two-point area (seen here: only the legend
    // swatch was drawn), so the band gets a middle point.
    const double lo = y0, hi = y1;
    auto band = make_table({{"x", {a, 0.5 * (a + b), b}}, {"lo", {lo, lo, lo}}, {"hi", {hi, hi, hi}}});
    auto* area = vtkPlotArea::SafeDownCast(chart->AddPlot(vtkChart::AREA));
    area->SetInputData(band);
    area->SetInputArray(0, "x");
    area->SetInputArray(1, "lo");
    area->SetInputArray(2, "hi");
    area->SetColor(kBand.r, kBand.g, kBand.b, 90);
    area->GetBrush()->SetColor(kBand.r, kBand.g, kBand.b, 90);
    area->SetLabel(spec.shaded_label);
    for (double e : {a, b})
      add_line(chart, make_table({{"x", {e, e}}, {"y", {y0, y1}}}), {200, 130, 0}, 1.5f, "", false,
               vtkPen::DASH_LINE);
  }

  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const auto& s = spec.series[k];
    const Rgb c = s.colour ? *s.colour : kSeries[k % std::size(kSeries)];
    auto table = make_table({{"x", s.x}, {"y", s.y}});
    if (s.style == PlotSeries::Style::Points) {
      auto* pts = vtkPlotPoints::SafeDownCast(chart->AddPlot(vtkChart::POINTS));
      pts->SetInputData(table, 0, 1);
      pts->SetColor(c.r, c.g, c.b, 255);
      pts->SetMarkerStyle(vtkPlotPoints::CIRCLE);
      pts->SetMarkerSize(4.0f * s.width);
      pts->SetLabel(s.name);
      pts->SetLegendVisibility(!s.name.empty());
    } else {
      auto* line = add_line(chart, table, c, s.width, s.name, !s.name.empty());
      if (s.style == PlotSeries::Style::Segments) line->SetPolyLine(false);
    }
  }

  for (std::size_t k = 0; k < spec.markers.size(); ++k) {
    const auto& m = spec.markers[k];
    const Rgb c = m.colour ? *m.colour : kMarkers[k % std::size(kMarkers)];
    const bool h = m.orientation == Marker::Orientation::Horizontal;
    auto t = h ? make_table({{"x", {x0, x1}}, {"y", {m.value, m.value}}})
               : make_table({{"x", {m.value, m.value}}, {"y", {y0, y1}}});
    add_line(chart, t, c, 1.5f, m.label, !m.label.empty(), vtkPen::DASH_LINE);
  }

  cv.fixed_axes(spec.xlabel, spec.ylabel, x0, x1, y0, y1, spec.x_ticks);
  auto* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  auto* left = chart->GetAxis(vtkAxis::LEFT);

  // First render lays out the axes; their scene positions then place the marker labels.
  view->GetRenderWindow()->Render();
  std::vector<vtkSmartPointer<vtkTextActor>> labels;
  const float* bx1 = bottom->GetPoint1();
  const float* bx2 = bottom->GetPoint2();
  const float* ly1 = left->GetPoint1();
  const float* ly2 = left->GetPoint2();
  auto px = [&](double x) { return bx1[0] + (x - x0) / (x1 - x0) * (bx2[0] - bx1[0]); };
  auto py = [&](double y) { return ly1[1] + (y - y0) / (y1 - y0) * (ly2[1] - ly1[1]); };
  for (std::size_t k = 0; k < spec.markers.size(); ++k) {
    const auto& m = spec.markers[k];
    if (m.label.empty()) continue;
    const Rgb c = m.colour ? *m.colour : kMarkers[k % std::size(kMarkers)];
    auto text = vtkSmartPointer<vtkTextActor>::New();
    text->SetInput(m.label.c_str());
    auto* tp = text->GetTextProperty();
    tp->SetFontSize(font);
    detail::apply_font(tp);
    detail::set_colour(tp, c);
    if (m.orientation == Marker::Orientation::Horizontal) {
      tp->SetJustificationToLeft();
      tp->SetVerticalJustificationToBottom();
      text->SetDisplayPosition(int(px(x0)) + 6, int(py(m.value)) + 3);
    } else {
      tp->SetJustificationToLeft();
      tp->SetVerticalJustificationToTop();
      // Stagger vertical labels so neighbouring markers do not overprint.
      text->SetDisplayPosition(int(px(m.value)) + 4,
                               int(py(y1)) - 4 - int(k % 3) * (font + 4));
    }
    view->GetRenderer()->AddActor2D(text);
    labels.push_back(text);
  }
  view->GetRenderWindow()->Render();
  detail::write_window_png(view->GetRenderWindow(), spec.path);
  view->GetRenderWindow()->Finalize();
}

void render_bar_chart(const BarSpec& spec) {
  if (spec.width < 64 || spec.height < 64 || spec.width > 16384 || spec.height > 16384)
    throw std::invalid_argument("viz::render_bar_chart: image size out of range");
  if (spec.path.empty()) throw std::invalid_argument("viz::render_bar_chart: no output path");
  if (spec.categories.empty()) throw std::invalid_argument("viz::render_bar_chart: no categories");
  if (spec.series.empty()) throw std::invalid_argument("viz::render_bar_chart: no series");
  Range ry;
  ry.add(0.0);
  for (const auto& s : spec.series) {
    if (s.values.size() != spec.categories.size())
      throw std::invalid_argument("viz::render_bar_chart: series '" + s.name + "' has " + std::to_string(s.values.size()) +
                                  " values for " + std::to_string(spec.categories.size()) + " categories");
    for (double v : s.values) ry.add(v);
  }
  for (const auto& m : spec.markers) {
    if (m.orientation != Marker::Orientation::Horizontal)
      throw std::invalid_argument("viz::render_bar_chart: only horizontal markers");
    ry.add(m.value);
  }
  require_display();
  const std::size_t n = spec.categories.size();
  const double x0 = 0.4, x1 = static_cast<double>(n) + 0.6;
  auto [y0, y1] = spec.y_range ? *spec.y_range : ry.padded(0.06);
  if (!spec.y_range && ry.lo >= 0) y0 = 0;
  if (!(y1 > y0)) throw std::invalid_argument("viz::render_bar_chart: empty axis range");

  ChartView cv(spec.width, spec.height, spec.title);
  vtkContextView* view = cv.view;
  vtkChartXY* chart = cv.chart;
  chart->SetShowLegend(spec.series.size() > 1 || !spec.markers.empty());
  chart->SetAutoAxes(false);
  chart->SetBarWidthFraction(0.8f);

  std::vector<double> xs;
  for (std::size_t i = 0; i < n; ++i) xs.push_back(static_cast<double>(i + 1));
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const auto& s = spec.series[k];
    const Rgb c = s.colour ? *s.colour : kSeries[k % std::size(kSeries)];
    auto* bar = vtkPlotBar::SafeDownCast(chart->AddPlot(vtkChart::BAR));
    bar->SetInputData(make_table({{"x", xs}, {"y", s.values}}), 0, 1);
    bar->SetColor(c.r, c.g, c.b, 255);
    bar->SetLabel(s.name);
  }
  for (std::size_t k = 0; k < spec.markers.size(); ++k) {
    const auto& m = spec.markers[k];
    const Rgb c = m.colour ? *m.colour : kMarkers[k % std::size(kMarkers)];
    add_line(chart, make_table({{"x", {x0, x1}}, {"y", {m.value, m.value}}}), c, 1.5f, m.label, !m.label.empty(), vtkPen::DASH_LINE);
  }
  std::vector<std::pair<double, std::string>> ticks;
  for (std::size_t i = 0; i < n; ++i) ticks.push_back({xs[i], spec.categories[i]});
  cv.fixed_axes("", spec.ylabel, x0, x1, y0, y1, ticks);
  auto* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  bottom->GetGridPen()->SetLineType(vtkPen::NO_PEN);
  view->GetRenderWindow()->Render();
  detail::write_window_png(view->GetRenderWindow(), spec.path);
  view->GetRenderWindow()->Finalize();
}

}  // namespace viz
