#pragma once
// Neighbour search: a uniform cell grid, then a half Verlet list (each pair once, i < j) of all
// pairs closer than r_i + r_j + skin + margin. The caller rebuilds it when the largest
// displacement since the last build exceeds half the skin (dem/simulation.cpp).
#include <cstdint>
#include <vector>

#include "dem/particles.hpp"

namespace dem {

struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double h = 1;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::int32_t> start;   // size ncells + 1
  std::vector<Index> items;          // particle indices grouped by cell
  void build(const std::vector<Vec3>& x, double cell_size);
  void cell_coords(const Vec3& p, int& cx, int& cy, int& cz) const;
};

struct NeighborList {
  std::vector<std::uint32_t> offset;   // size N + 1; partners of i: nbr[offset[i] .. offset[i+1])
  std::vector<Index> nbr;
  std::size_t pairs() const { return nbr.size(); }
};

// Builds the half list. threads: OpenMP threads (result identical for any count).
void build_half_list(const ParticleStore& p, double skin, double margin, NeighborList& out, CellGrid& grid,
                     int threads);

// Order along a Morton (Z-order) curve of grid cells of the given size; stable within a cell.
std::vector<Index> morton_order(const std::vector<Vec3>& x, double cell_size);

}  // namespace dem
