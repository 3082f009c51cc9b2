#pragma once
// Colour maps used by snapshots and plots. Categorical colours are the Okabe–Ito palette
// (distinguishable with the common colour-vision deficiencies, none of them grey, which is kept
// for the tool). Continuous maps are piecewise-linear through published control points.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace viz {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

enum class ColourMap {
  Categorical,  ///< integer categories (soil layers), legend instead of a scalar bar
  Viridis,      ///< perceptually uniform, dark blue → yellow (speed)
  CoolWarm,     ///< Moreland diverging blue → grey → red
  Inferno,      ///< black → red → pale yellow (bond damage 0…1)
};

/// "categorical" (or "layers"), "viridis", "coolwarm", "inferno"; throws std::invalid_argument.
ColourMap colour_map_from_name(std::string_view name);
std::string colour_map_name(ColourMap map);

/// Colour of a continuous map at t ∈ [0, 1] (clamped; NaN gives the map's low end).
/// For ColourMap::Categorical, t is rounded to a category index.
Rgb map_colour(ColourMap map, double t);

/// The i-th categorical colour (cycles after the palette's 8 entries; negative i gives grey).
Rgb category_colour(int i);

/// Default soil-layer colours: surface, middle, deep.
inline constexpr std::array<Rgb, 3> kLayerColours{{{213, 94, 0}, {0, 158, 115}, {0, 114, 178}}};
inline constexpr std::array<const char*, 3> kLayerNames{{"surface", "middle", "deep"}};

/// Grey used for tool meshes.
inline constexpr Rgb kToolGrey{150, 150, 150};

}  // namespace viz
