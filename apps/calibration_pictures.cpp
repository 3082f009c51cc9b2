#include "apps/calibration_pictures.hpp"
#include "common/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <boost/math/distributions/students_t.hpp>

#include "viz_offscreen/contour.hpp"
#include "viz_offscreen/display.hpp"
#include "viz_offscreen/plot.hpp"

namespace trench::apps {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {
using trench::text::fmt;
constexpr viz::Rgb kBlue{31, 119, 180}, kGreen{44, 160, 44}, kRed{214, 39, 40}, kGrey{150, 150, 150},
    kBlack{20, 20, 20};
}  // namespace

std::pair<int, int> contour_axes(const calibration::FitResult& fit) {
  const int k = fit.model.factors();
  std::vector<std::pair<double, int>> lin;
  for (int j = 0; j < k; ++j) {
    const std::string& name = fit.model.factor_names[static_cast<std::size_t>(j)];
    double t = 0;
    for (const auto& ts : fit.terms)
      if (ts.name == name) t = std::abs(ts.t);
    lin.push_back({t, j});
  }
  std::stable_sort(lin.begin(), lin.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return {lin.at(0).second, lin.at(1).second};
}

namespace {

// An envelope calibration (calibration.json "mode": "envelope"): envelope.png, each layer's target
// line tau = c + sigma tan(phi), the fit's prediction at its solution and the DEM's verified means
// (whiskers +- sd), and the direct route's verification when there is one.
CalibrationPictures draw_envelope_pictures(const fs::path& dir, const ordered_json& j) {
  CalibrationPictures out;
  try {
    viz::PlotSpec p;
    p.title = "Shear strength envelope: targets, fit at each solution, DEM verification (mean +- sd)";
    p.xlabel = "normal stress [kPa]";
    p.ylabel = "shear strength [kPa]";
    const viz::Rgb colours[] = {{170, 0, 60}, {0, 110, 60}, {50, 70, 170}};
    std::vector<double> sigma;
    for (const auto& v : j.at("envelope_kPa")) sigma.push_back(v.get<double>());
    std::size_t L = 0;
    auto whiskered = [&](const ordered_json& s, const std::string& name, viz::Rgb col, float width) {
      viz::PlotSeries pts{name, sigma, {}}, wh{"", {}, {}};
      for (std::size_t m = 0; m < sigma.size(); ++m) {
        const double y = s.at("verified")[m].get<double>();
        pts.y.push_back(y);
        if (s["verified_sd"].is_array()) {
          const double e = s["verified_sd"][m].get<double>();
          wh.x.insert(wh.x.end(), {sigma[m], sigma[m]});
          wh.y.insert(wh.y.end(), {y - e, y + e});
        }
      }
      pts.style = viz::PlotSeries::Style::Points;
      pts.colour = col;
      pts.width = width;
      if (!wh.x.empty()) {
        wh.style = viz::PlotSeries::Style::Segments;
        wh.colour = col;
        p.series.push_back(wh);
      }
      p.series.push_back(pts);
    };
    for (const auto& s : j.at("solutions")) {
      const viz::Rgb col = colours[L++ % 3];
      const std::string layer = s.at("layer").get<std::string>();
      const auto& t = s.at("target");
      viz::PlotSeries line{"", {}, {}};
      if (t.contains("cohesion_kPa")) {
        const double c = t["cohesion_kPa"].get<double>(), tp = std::tan(t["friction_angle_deg"].get<double>() * M_PI / 180);
        line.name = layer + " target: c " + fmt("%.3g", c) + " kPa, phi " + fmt("%.3g", t["friction_angle_deg"].get<double>()) + " deg";
        line.x = {0.0, sigma.back()};
        line.y = {c, c + sigma.back() * tp};
      } else {
        line.name = layer + " target points";
        line.x = sigma;
        for (const auto& v : t.at("shear_strength_kPa")) line.y.push_back(v.get<double>());
      }
      line.colour = col;
      p.series.push_back(line);
      viz::PlotSeries pred{layer + " fit at the solution", sigma, {}};
      for (const auto& v : s.at("predicted")) pred.y.push_back(v.get<double>());
      pred.style = viz::PlotSeries::Style::Points;
      pred.colour = kGrey;
      pred.width = 1.5f;
      p.series.push_back(pred);
      whiskered(s, layer + " DEM (c " + fmt("%.3g", s["verified_line"]["cohesion_kPa"].get<double>()) + " kPa, phi " +
                       fmt("%.3g", s["verified_line"]["friction_angle_deg"].get<double>()) + " deg)", col, 2.5f);
    }
    if (j.contains("direct") && j["direct"].is_object())
      for (const auto& s : j["direct"]["solutions"]) whiskered(s, s.at("layer").get<std::string>() + " direct route, DEM", kBlack, 1.8f);
    p.x_range = std::make_pair(0.0, 1.05 * sigma.back());
    p.width = 1200;
    p.height = 800;
    p.path = dir / "envelope.png";
    viz::render_plot(p);
    out.files.push_back("envelope.png");
  } catch (const std::exception& e) {
    out.skipped = std::string("rendering failed: ") + e.what();
    out.files.clear();
  }
  return out;
}

}  // namespace

CalibrationPictures draw_calibration_pictures(const fs::path& dir, const ordered_json& j, const calibration::FitResult& fit) {
  CalibrationPictures out;
  std::string why;
  if (!viz::display_available(&why)) {
    out.skipped = "no X display (" + why + "): effects.png, contours_<layer>.png and verification.png not drawn. Run under "
                  "`xvfb-run -a` (package xvfb) or with DISPLAY set.";
    return out;
  }
  if (j.value("mode", std::string()) == "envelope") return draw_envelope_pictures(dir, j);
  try {
    const std::string response = j.at("response").get<std::string>();
    const std::string test = j.at("test").get<std::string>();
    const std::string unit = test == "aor" ? "deg" : "kPa";
    // 0. the screen's effects (|t| against the dummies) and the path of steepest ascent
    if (j.contains("screen") && j["screen"].is_object()) {
      const auto& sc = j["screen"];
      std::vector<std::pair<double, std::string>> ts;
      for (const auto& f : sc["factors"]) ts.push_back({std::abs(f["t"].get<double>()), f["name"].get<std::string>() + " " + f["key"].get<std::string>()});
      std::stable_sort(ts.begin(), ts.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      viz::BarSpec b;
      b.title = "Plackett-Burman screen of " + response + ": |t| of each candidate (error from " +
                std::to_string(sc["dummies"].size()) + " dummy columns)";
      b.ylabel = "|t| = |effect| / standard error";
      viz::BarSeries s{"|t|", {}, kBlue};
      for (const auto& [t, name] : ts) b.categories.push_back(name), s.values.push_back(t);
      b.series = {s};
      const int df = sc["df"].get<int>();
      if (df > 0) {
        const boost::math::students_t dist(df);
        const double alpha = sc["alpha"].get<double>();
        const double tc = boost::math::quantile(boost::math::complement(dist, alpha / 2));
        b.markers = {{viz::Marker::Orientation::Horizontal, tc, "p = " + fmt("%g", alpha) + " (t = " + fmt("%.2f", tc) + ", df " + std::to_string(df) + ")", kRed}};
      }
      b.width = 1400;
      b.height = 700;
      b.path = dir / "screen.png";
      viz::render_bar_chart(b);
      out.files.push_back("screen.png");
    }
    if (j.contains("ascent") && j["ascent"].is_object() && j["ascent"].contains("steps")) {
      const auto& as = j["ascent"];
      viz::PlotSpec p;
      p.title = "Path of steepest " + as["direction"].get<std::string>() + " (lead " + as["lead"].get<std::string>() + ", mean of " +
                std::to_string(as["replicates"].get<int>()) + " run(s) a step)";
      p.xlabel = "step";
      p.ylabel = response + " [" + unit + "]";
      viz::PlotSeries line{"DEM mean", {}, {}};
      viz::PlotSeries pts{"", {}, {}};
      for (const auto& st : as["steps"]) {
        line.x.push_back(st["step"].get<double>()), line.y.push_back(st["mean"].get<double>());
        pts.x.push_back(st["step"].get<double>()), pts.y.push_back(st["mean"].get<double>());
      }
      line.colour = kBlue;
      pts.style = viz::PlotSeries::Style::Points;
      pts.colour = kBlue;
      pts.width = 2.5f;
      p.series = {line, pts};
      const viz::Rgb tc[] = {{170, 0, 60}, {0, 90, 50}, {90, 50, 140}};
      std::size_t q = 0;
      for (const auto& s : j.at("solutions"))
        p.markers.push_back({viz::Marker::Orientation::Horizontal, s["target"].get<double>(),
                             "target " + s["layer"].get<std::string>() + " " + fmt("%.4g", s["target"].get<double>()), tc[q++ % 3]});
      p.width = 1100;
      p.height = 650;
      p.path = dir / "ascent.png";
      viz::render_plot(p);
      out.files.push_back("ascent.png");
    }
    // 1. effects: |t| of every term but the intercept, Pareto order
    {
      std::vector<const calibration::TermStats*> ts;
      for (const auto& t : fit.terms)
        if (t.name != "1") ts.push_back(&t);
      std::stable_sort(ts.begin(), ts.end(), [](const auto* a, const auto* b) { return std::abs(a->t) > std::abs(b->t); });
      viz::BarSpec b;
      b.title = "Response surface of " + response + ": |t| of each term (" + std::to_string(fit.n) + " runs, R2 " +
                fmt("%.3f", fit.r2) + ")";
      b.ylabel = "|t| = |coefficient| / standard error";
      viz::BarSeries s{"|t|", {}, kBlue};
      for (const auto* t : ts) {
        b.categories.push_back(t->name);
        s.values.push_back(std::abs(t->t));
      }
      b.series = {s};
      if (fit.df_residual > 0) {
        const boost::math::students_t dist(fit.df_residual);
        const double tc = boost::math::quantile(boost::math::complement(dist, 0.025));
        b.markers = {{viz::Marker::Orientation::Horizontal, tc, "p = 0.05 (t = " + fmt("%.2f", tc) + ", df " + std::to_string(fit.df_residual) + ")", kRed}};
      }
      b.width = 1400;
      b.height = 700;
      b.path = dir / "effects.png";
      viz::render_bar_chart(b);
      out.files.push_back("effects.png");
    }
    // 2. contours per layer over the two strongest factors, the others at the layer's solution
    const auto& factors = j.at("factors");
    const auto [a, c] = contour_axes(fit);
    const int k = fit.model.factors();
    for (const auto& s : j.at("solutions")) {
      const std::string layer = s.at("layer").get<std::string>();
      const double target = s.at("target").get<double>();
      std::vector<double> x0;
      for (const auto& v : s.at("coded")) x0.push_back(v.get<double>());
      auto natural = [&](int f, double coded) {
        const double lo = factors[static_cast<std::size_t>(f)]["low"].get<double>(), hi = factors[static_cast<std::size_t>(f)]["high"].get<double>();
        return 0.5 * (lo + hi) + coded * 0.5 * (hi - lo);
      };
      auto model_at = [&](double ua, double uc) {
        Eigen::VectorXd x(k);
        for (int q = 0; q < k; ++q) x[q] = x0[static_cast<std::size_t>(q)];
        x[a] = ua;
        x[c] = uc;
        return fit.model.predict(x);
      };
      // the grid in coded units; levels evenly over the range the plot shows
      double lo = 1e300, hi = -1e300;
      for (int ia = 0; ia <= 40; ++ia)
        for (int ic = 0; ic <= 40; ++ic) {
          const double v = model_at(-1 + ia / 20.0, -1 + ic / 20.0);
          lo = std::min(lo, v), hi = std::max(hi, v);
        }
      viz::PlotSpec p;
      std::string fixed;
      for (int q = 0; q < k; ++q)
        if (q != a && q != c)
          fixed += (fixed.empty() ? "" : ", ") + factors[static_cast<std::size_t>(q)]["name"].get<std::string>() + " = " +
                   fmt("%.4g", natural(q, x0[static_cast<std::size_t>(q)]));
      p.title = layer + ": fitted " + response + " (target " + fmt("%.4g", target) + " " + unit + ")" +
                (fixed.empty() ? std::string() : "; " + fixed);
      p.xlabel = factors[static_cast<std::size_t>(a)]["name"].get<std::string>() + " " + factors[static_cast<std::size_t>(a)]["key"].get<std::string>();
      p.ylabel = factors[static_cast<std::size_t>(c)]["name"].get<std::string>() + " " + factors[static_cast<std::size_t>(c)]["key"].get<std::string>();
      const viz::Rgb palette[] = {{69, 117, 180}, {116, 173, 209}, {171, 217, 233}, {224, 200, 144}, {253, 174, 97}, {244, 109, 67}, {215, 48, 39}};
      const int levels = 7;
      auto to_natural = [&](viz::ContourSegments cs) {
        for (double& v : cs.x) v = natural(a, v);
        for (double& v : cs.y) v = natural(c, v);
        return cs;
      };
      for (int l = 0; l < levels; ++l) {
        const double level = lo + (hi - lo) * (l + 0.5) / levels;
        const auto cs = to_natural(viz::contour_segments(model_at, -1, 1, -1, 1, 60, 60, level));
        if (cs.size() == 0) continue;
        viz::PlotSeries ser{fmt("%.4g ", level) + unit, cs.x, cs.y};
        ser.style = viz::PlotSeries::Style::Segments;
        ser.colour = palette[l];
        ser.width = 1.5f;
        p.series.push_back(ser);
      }
      const auto ct = to_natural(viz::contour_segments(model_at, -1, 1, -1, 1, 120, 120, target));
      if (ct.size() > 0) {
        viz::PlotSeries ser{"target " + fmt("%.4g ", target) + unit, ct.x, ct.y};
        ser.style = viz::PlotSeries::Style::Segments;
        ser.colour = kBlack;
        ser.width = 3.0f;
        p.series.push_back(ser);
      }
      viz::PlotSeries sol{"calibrated point", {natural(a, x0[static_cast<std::size_t>(a)])}, {natural(c, x0[static_cast<std::size_t>(c)])}};
      sol.style = viz::PlotSeries::Style::Points;
      sol.colour = kRed;
      sol.width = 3.0f;
      p.series.push_back(sol);
      p.x_range = std::make_pair(natural(a, -1), natural(a, 1));
      p.y_range = std::make_pair(natural(c, -1), natural(c, 1));
      p.width = 1100;
      p.height = 800;
      p.path = dir / ("contours_" + layer + ".png");
      viz::render_plot(p);
      out.files.push_back("contours_" + layer + ".png");
    }
    // 3. verification errors per layer and step
    {
      viz::PlotSpec p;
      p.title = "Verification: (DEM mean - target) / target; whiskers: standard error of the mean";
      p.xlabel = "layer";
      p.ylabel = "verification error [%]";
      const auto& sols = j.at("solutions");
      std::size_t steps = 0;
      for (const auto& s : sols) steps = std::max(steps, s.contains("refinement") ? s["refinement"].size() : std::size_t(0));
      struct Track {
        std::string name;
        viz::Rgb colour;
        viz::PlotSeries pts, whiskers;
      };
      std::vector<Track> tracks;
      auto track = [&](const std::string& name, viz::Rgb col) -> Track& {
        for (auto& t : tracks)
          if (t.name == name) return t;
        tracks.push_back({name, col, {name, {}, {}}, {"", {}, {}}});
        return tracks.back();
      };
      auto add = [&](Track& t, double x, const ordered_json& st, double target) {
        const double e = 100 * st.at("verification_error").get<double>();
        t.pts.x.push_back(x), t.pts.y.push_back(e);
        if (st.contains("verified_sd") && st["verified_sd"].is_number() && st.contains("verified_runs") && st["verified_runs"].size() > 1) {
          const double w = 100 * st["verified_sd"].get<double>() / std::sqrt(static_cast<double>(st["verified_runs"].size())) / target;
          t.whiskers.x.insert(t.whiskers.x.end(), {x, x});
          t.whiskers.y.insert(t.whiskers.y.end(), {e - w, e + w});
        }
      };
      const viz::Rgb step_colours[] = {{158, 202, 225}, {66, 146, 198}, {8, 81, 156}, {8, 48, 107}};
      for (std::size_t L = 0; L < sols.size(); ++L) {
        const auto& s = sols[L];
        const double target = s.at("target").get<double>();
        const double x = static_cast<double>(L + 1);
        const std::size_t ns = s.contains("refinement") ? s["refinement"].size() : 0;
        const double span = 0.45, dx = span / static_cast<double>(steps + 1);
        if (ns > 0) {
          add(track("response surface, first solution", step_colours[0]), x - 0.3, s.at("unrefined"), target);
          const bool confirmed = s.contains("confirmation");
          for (std::size_t q = 0; q < ns; ++q)
            add(track("refinement step " + std::to_string(q + 1) + (q + 1 == ns && !confirmed ? " (the calibration)" : ""),
                      step_colours[std::min<std::size_t>(q + 1, 3)]),
                x - 0.3 + dx * static_cast<double>(q + 1), s["refinement"][q], target);
          if (confirmed) add(track("confirmation at the pooled solution (the calibration)", kRed), x + 0.15, s["confirmation"], target);
        } else {
          if (s.contains("confirmation")) add(track("confirmation (the calibration)", kRed), x + 0.15, s["confirmation"], target);
          else add(track("response surface (the calibration)", kBlue), x - 0.1, s, target);
        }
        p.x_ticks.push_back({x, s.at("layer").get<std::string>()});
      }
      if (j.contains("direct") && j["direct"].is_object())
        for (std::size_t L = 0; L < j["direct"]["solutions"].size(); ++L) {
          const auto& s = j["direct"]["solutions"][L];
          add(track("direct route (BOBYQA)", kGreen), static_cast<double>(L + 1) + 0.3, s, s.at("target").get<double>());
        }
      for (auto& t : tracks) {
        t.pts.style = viz::PlotSeries::Style::Points;
        t.pts.colour = t.colour;
        t.pts.width = 2.5f;
        t.whiskers.style = viz::PlotSeries::Style::Segments;
        t.whiskers.colour = t.colour;
        t.whiskers.width = 2.0f;
        if (!t.whiskers.x.empty()) p.series.push_back(t.whiskers);
        p.series.push_back(t.pts);
      }
      const double bar = 100 * j.value("bar", 0.03);
      p.markers = {{viz::Marker::Orientation::Horizontal, bar, "+" + fmt("%.0f", bar) + " % (the bar)", kGrey},
                   {viz::Marker::Orientation::Horizontal, -bar, "-" + fmt("%.0f", bar) + " %", kGrey},
                   {viz::Marker::Orientation::Horizontal, 0.0, "target", kBlack}};
      p.x_range = std::make_pair(0.4, static_cast<double>(sols.size()) + 0.6);
      p.width = 1200;
      p.height = 700;
      p.path = dir / "verification.png";
      viz::render_plot(p);
      out.files.push_back("verification.png");
    }
  } catch (const std::exception& e) {
    out.skipped = std::string("rendering failed: ") + e.what();
    out.files.clear();
  }
  return out;
}

}  // namespace trench::apps
