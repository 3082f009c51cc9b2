// The soil bin's measurements for its report (split from soil_bin.cpp, issue #22): per-layer
// counts, densities (whole layer and interior) and coordination numbers of a state.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/random.hpp"
#include "dem/soil_bin.hpp"

namespace dem {

std::vector<SoilLayerReport> measure_layers(const SoilBinSpec& spec, const Simulation& sim) {
  const auto& p = sim.particles;
  std::vector<SoilLayerReport> out(spec.layers.size());
  std::vector<double> contacts(spec.layers.size(), 0);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const SoilLayerSpec& L = spec.layers[k];
    out[k].name = L.name;
    out[k].material = L.soil.name;
    out[k].top = L.top;
    out[k].bottom = L.bottom;
    out[k].moisture = L.moisture;
  }
  std::vector<int> lay(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = -p.x[i].z();
    const int k = spec.layer_of_depth(d);   // clamped: a centre lifted above z = 0 counts in the top layer
    lay[i] = k;
    if (k < 0) continue;
    out[k].particles += 1;
    out[k].mass += p.mass[i];
  }
  // particle-particle contacts per particle: pairs of the half list whose spheres overlap
  const NeighborList& nl = sim.neighbor_list();
  for (std::size_t i = 0; i + 1 < nl.offset.size() && i < p.size(); ++i)
    for (std::uint32_t q = nl.offset[i]; q < nl.offset[i + 1]; ++q) {
      const std::size_t j = static_cast<std::size_t>(nl.nbr[q]);
      const double rs = p.radius[i] + p.radius[j];
      if (sim.params.periodic.min_image(p.x[i] - p.x[j]).squaredNorm() >= rs * rs) continue;
      if (lay[i] >= 0) contacts[lay[i]] += 1;
      if (lay[j] >= 0) contacts[lay[j]] += 1;
    }
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double vol = spec.length * spec.width * (out[k].bottom - out[k].top);
    out[k].bulk_density = out[k].mass / vol;
    out[k].solid_fraction = out[k].bulk_density / spec.layers[k].soil.density;
    out[k].mean_coordination = out[k].particles ? contacts[k] / static_cast<double>(out[k].particles) : 0.0;
  }
  // Interior solid fraction: the fraction of random points inside some sphere, over the layer's
  // box one largest diameter away from the side and end walls, the bottom and the free surface
  // (counting centres there would be biased by the walls' ordered layers of particles).
  if (p.size() > 0) {
    const double band = spec.max_diameter();
    double rmax = 0;
    for (double r : p.radius) rmax = std::max(rmax, r);
    const double h = 2 * rmax;
    const Vec3 lo(0, -0.5 * spec.width, -spec.depth);
    const long nx = std::max(1L, static_cast<long>(std::ceil(spec.length / h)));
    const long ny = std::max(1L, static_cast<long>(std::ceil(spec.width / h)));
    const long nz = std::max(1L, static_cast<long>(std::ceil((spec.depth + h) / h)));   // room above z = 0
    auto cell = [&](const Vec3& x, long& cx, long& cy, long& cz) {
      cx = std::clamp(static_cast<long>(std::floor((x.x() - lo.x()) / h)), 0L, nx - 1);
      cy = std::clamp(static_cast<long>(std::floor((x.y() - lo.y()) / h)), 0L, ny - 1);
      cz = std::clamp(static_cast<long>(std::floor((x.z() - lo.z()) / h)), 0L, nz - 1);
    };
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx * ny * nz));
    for (std::size_t i = 0; i < p.size(); ++i) {
      long cx, cy, cz;
      cell(p.x[i], cx, cy, cz);
      grid[static_cast<std::size_t>((cz * ny + cy) * nx + cx)].push_back(static_cast<std::uint32_t>(i));
    }
    auto inside = [&](const Vec3& q) {
      long cx, cy, cz;
      cell(q, cx, cy, cz);
      for (long dz = -1; dz <= 1; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const long X = cx + dx, Y = cy + dy, Z = cz + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
            for (std::uint32_t i : grid[static_cast<std::size_t>((Z * ny + Y) * nx + X)])
              if ((p.x[i] - q).squaredNorm() < p.radius[i] * p.radius[i]) return true;
          }
      return false;
    };
    PackingRng rng(0x5eedULL, PackingRng::kSoilBin);   // fixed: the measurement is deterministic
    constexpr int kSamples = 100000;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double z_top = -std::max(out[k].top, k == 0 ? band : 0.0);
      const double z_bot = -std::min(out[k].bottom, spec.depth - band);
      const double x0 = band, x1 = spec.length - band, y0 = -0.5 * spec.width + band, y1 = 0.5 * spec.width - band;
      if (!(x1 > x0 && y1 > y0 && z_top > z_bot)) continue;
      int hit = 0;
      for (int q = 0; q < kSamples; ++q) {
        const double ux = rng.uniform(), uy = rng.uniform(), uz = rng.uniform();
        if (inside(Vec3(x0 + (x1 - x0) * ux, y0 + (y1 - y0) * uy, z_bot + (z_top - z_bot) * uz))) ++hit;
      }
      out[k].solid_fraction_interior = static_cast<double>(hit) / kSamples;
    }
  }
  return out;
}

}  // namespace dem
