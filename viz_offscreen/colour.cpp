#include "viz_offscreen/colour.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace viz {
namespace {

struct Stop {
  double t;
  Rgb c;
};

// Viridis (matplotlib), 9 evenly spaced samples.
constexpr Stop kViridis[] = {{0.000, {68, 1, 84}},    {0.125, {71, 44, 122}},
                             {0.250, {59, 81, 139}},  {0.375, {44, 113, 142}},
                             {0.500, {33, 144, 141}}, {0.625, {39, 173, 129}},
                             {0.750, {92, 200, 99}},  {0.875, {170, 220, 50}},
                             {1.000, {253, 231, 37}}};
// Moreland's cool–warm diverging map.
constexpr Stop kCoolWarm[] = {{0.00, {59, 76, 192}},  {0.25, {141, 176, 254}},
                              {0.50, {221, 221, 221}}, {0.75, {244, 154, 123}},
                              {1.00, {180, 4, 38}}};
// Inferno (matplotlib), 9 evenly spaced samples.
constexpr Stop kInferno[] = {{0.000, {0, 0, 4}},      {0.125, {31, 12, 72}},
                             {0.250, {85, 15, 109}},  {0.375, {136, 34, 106}},
                             {0.500, {186, 54, 85}},  {0.625, {227, 89, 51}},
                             {0.750, {249, 140, 10}}, {0.875, {249, 201, 50}},
                             {1.000, {252, 255, 164}}};
// Okabe–Ito, without black and grey.
constexpr Rgb kCategories[] = {{213, 94, 0},   {0, 158, 115}, {0, 114, 178}, {230, 159, 0},
                               {86, 180, 233}, {204, 121, 167}, {240, 228, 66}, {120, 60, 20}};

template <std::size_t N>
Rgb interpolate(const Stop (&stops)[N], double t) {
  if (!(t >= 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  for (std::size_t i = 1; i < N; ++i) {
    if (t <= stops[i].t) {
      const double u = (t - stops[i - 1].t) / (stops[i].t - stops[i - 1].t);
      auto mix = [u](std::uint8_t a, std::uint8_t b) {
        return static_cast<std::uint8_t>(std::lround(a + u * (double(b) - double(a))));
      };
      return {mix(stops[i - 1].c.r, stops[i].c.r), mix(stops[i - 1].c.g, stops[i].c.g),
              mix(stops[i - 1].c.b, stops[i].c.b)};
    }
  }
  return stops[N - 1].c;
}

}  // namespace

ColourMap colour_map_from_name(std::string_view name) {
  if (name == "categorical" || name == "layers") return ColourMap::Categorical;
  if (name == "viridis") return ColourMap::Viridis;
  if (name == "coolwarm") return ColourMap::CoolWarm;
  if (name == "inferno") return ColourMap::Inferno;
  throw std::invalid_argument("viz: unknown colour map '" + std::string(name) +
                              "' (known: categorical, layers, viridis, coolwarm, inferno)");
}

std::string colour_map_name(ColourMap map) {
  switch (map) {
    case ColourMap::Categorical: return "categorical";
    case ColourMap::Viridis: return "viridis";
    case ColourMap::CoolWarm: return "coolwarm";
    case ColourMap::Inferno: return "inferno";
  }
  return "?";
}

Rgb category_colour(int i) {
  if (i < 0) return {90, 90, 90};
  return kCategories[static_cast<std::size_t>(i) % std::size(kCategories)];
}

Rgb map_colour(ColourMap map, double t) {
  switch (map) {
    case ColourMap::Categorical: return category_colour(std::isfinite(t) ? int(std::lround(t)) : -1);
    case ColourMap::Viridis: return interpolate(kViridis, t);
    case ColourMap::CoolWarm: return interpolate(kCoolWarm, t);
    case ColourMap::Inferno: return interpolate(kInferno, t);
  }
  return {};
}

}  // namespace viz
