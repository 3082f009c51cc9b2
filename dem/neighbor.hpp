#pragma once
// Neighbour search: a uniform cell grid, then a half Verlet list (each pair once, i < j) of all
// pairs closer than r_i + r_j + skin + margin. The caller rebuilds it when the largest
// displacement since the last build exceeds half the skin (dem/simulation.cpp).
#include <array>
#include <cstdint>
#include <vector>

#include "dem/particles.hpp"
#include "dem/periodic.hpp"

namespace dem {

struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double h = 1;                      // nominal cell size; along a periodic axis the period is
  Vec3 hc = Vec3::Ones();            // split into whole cells of size hc[k] >= h
  int nx = 1, ny = 1, nz = 1;
  std::array<bool, 3> wrap{false, false, false};   // periodic axes (cells wrap around)
  std::vector<std::int32_t> start;   // size ncells + 1
  std::vector<Index> items;          // particle indices grouped by cell
  // Positions along the box's periodic axes must lie in [lo, hi) (PeriodicBox::wrap).
  void build(const std::vector<Vec3>& x, double cell_size, const PeriodicBox* box = nullptr);
  void cell_coords(const Vec3& p, int& cx, int& cy, int& cz) const;
  // Calls f(c) for each distinct cell index adjacent to (cx, cy, cz), the cell itself included:
  // the 3 x 3 x 3 block clipped at open faces and wrapped (without repeats) along periodic axes.
  template <class F>
  void for_each_adjacent(int cx, int cy, int cz, F&& f) const {
    int ax[3], ay[3], az[3];
    const int na = adjacent(cx, nx, wrap[0], ax), nb = adjacent(cy, ny, wrap[1], ay), nc = adjacent(cz, nz, wrap[2], az);
    for (int c = 0; c < nc; ++c)
      for (int b = 0; b < nb; ++b)
        for (int a = 0; a < na; ++a) f((az[c] * ny + ay[b]) * nx + ax[a]);
  }

 private:
  // the distinct indices among c - 1, c, c + 1 (wrapped or clipped) in out; returns how many
  static int adjacent(int c, int n, bool wrapped, int* out) {
    int m = 0;
    for (int d = -1; d <= 1; ++d) {
      int v = c + d;
      if (wrapped) v = (v + n) % n;
      else if (v < 0 || v >= n) continue;
      bool seen = false;
      for (int k = 0; k < m; ++k) seen = seen || out[k] == v;
      if (!seen) out[m++] = v;
    }
    return m;
  }
};

struct NeighborList {
  std::vector<std::uint32_t> offset;   // size N + 1; partners of i: nbr[offset[i] .. offset[i+1])
  std::vector<Index> nbr;
  std::size_t pairs() const { return nbr.size(); }
};

// Builds the half list. threads: OpenMP threads (result identical for any count). With a periodic
// box, pairs are found through the nearest images (positions wrapped into the box first).
void build_half_list(const ParticleStore& p, double skin, double margin, NeighborList& out, CellGrid& grid,
                     int threads, const PeriodicBox* box = nullptr);

// Order along a Morton (Z-order) curve of grid cells of the given size; stable within a cell.
// (Unchanged by periodic axes: it only orders particles for memory locality.)
std::vector<Index> morton_order(const std::vector<Vec3>& x, double cell_size);

}  // namespace dem
