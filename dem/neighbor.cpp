#include "dem/neighbor.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace dem {

void CellGrid::build(const std::vector<Vec3>& x, double cell_size, const PeriodicBox* box) {
  const std::size_t n = x.size();
  Vec3 mn = Vec3::Constant(0), mx = Vec3::Constant(0);
  if (n) {
    mn = mx = x[0];
    for (const auto& p : x) {
      // every position, not only the extremes: min/max drop a NaN that is not the first
      if (!p.allFinite()) throw std::runtime_error("neighbour search: non-finite particle position");
      mn = mn.cwiseMin(p);
      mx = mx.cwiseMax(p);
    }
  }
  for (int k = 0; k < 3; ++k) {
    wrap[k] = box && box->axis[k];
    if (wrap[k]) {   // the whole period, whatever the particles span
      mn[k] = box->lo[k];
      mx[k] = box->hi[k];
    }
  }
  h = cell_size;
  // keep the number of cells bounded (sparse or very spread systems): at most ~ 8 N + 64
  const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
  // counted in double and converted only once bounded: a particle far away (a fuzzed checkpoint
  // put one at 1e14 cell sizes) must not overflow an int
  int cells_along[3];
  for (;;) {
    double along[3], cells = 1;
    for (int k = 0; k < 3; ++k) {
      const double ext = std::floor((mx[k] - mn[k]) / h);
      along[k] = wrap[k] ? std::max(1.0, ext) : ext + 1;
      cells *= along[k];
    }
    if (cells <= max_cells) {
      for (int k = 0; k < 3; ++k) cells_along[k] = static_cast<int>(along[k]);
      break;
    }
    h *= 1.26;
  }
  lo = mn;
  nx = cells_along[0];
  ny = cells_along[1];
  nz = cells_along[2];
  for (int k = 0; k < 3; ++k) hc[k] = wrap[k] ? (mx[k] - mn[k]) / cells_along[k] : h;
  const std::size_t nc = static_cast<std::size_t>(nx) * ny * nz;
  start.assign(nc + 1, 0);
  std::vector<std::int32_t> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    cell_coords(x[i], cx, cy, cz);
    cell[i] = (cz * ny + cy) * nx + cx;
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < nc; ++c) start[c + 1] += start[c];
  items.resize(n);
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) items[fill[cell[i]]++] = static_cast<Index>(i);
}

void CellGrid::cell_coords(const Vec3& p, int& cx, int& cy, int& cz) const {
  // clamped before the conversion (the same cell for every position in range; no overflow out of it)
  cx = static_cast<int>(std::clamp((p.x() - lo.x()) / hc.x(), 0.0, static_cast<double>(nx - 1)));
  cy = static_cast<int>(std::clamp((p.y() - lo.y()) / hc.y(), 0.0, static_cast<double>(ny - 1)));
  cz = static_cast<int>(std::clamp((p.z() - lo.z()) / hc.z(), 0.0, static_cast<double>(nz - 1)));
}

void build_half_list(const ParticleStore& p, double skin, double margin, NeighborList& out, CellGrid& grid,
                     int threads, const PeriodicBox* box) {
  const std::size_t n = p.size();
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const double reach = skin + margin;
  const bool periodic = box && box->any();
  grid.build(p.x, 2 * rmax + reach, periodic ? box : nullptr);
  const int nthreads = std::max(1, threads);
  std::vector<std::vector<Index>> part(nthreads);
  std::vector<std::uint32_t> count(n + 1, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int tid = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t b = n * tid / nt, e = n * (tid + 1) / nt;
    auto& mine = part[tid];
    mine.clear();
    mine.reserve((e - b) * 8);
    for (std::size_t i = b; i < e; ++i) {
      const Vec3 xi = p.x[i];
      const double ri = p.radius[i];
      int cx, cy, cz;
      grid.cell_coords(xi, cx, cy, cz);
      const std::size_t before = mine.size();
      grid.for_each_adjacent(cx, cy, cz, [&](int c) {
        for (std::int32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
          const Index j = grid.items[k];
          if (static_cast<std::size_t>(j) <= i) continue;
          const double cut = ri + p.radius[j] + reach;
          const Vec3 d = periodic ? box->min_image(p.x[j] - xi) : Vec3(p.x[j] - xi);
          if (d.squaredNorm() < cut * cut) mine.push_back(j);
        }
      });
      std::sort(mine.begin() + before, mine.end());
      count[i + 1] = static_cast<std::uint32_t>(mine.size() - before);
    }
  }
  out.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + count[i + 1];
  out.nbr.resize(out.offset[n]);
  std::size_t pos = 0;
  for (auto& v : part) {
    std::copy(v.begin(), v.end(), out.nbr.begin() + pos);
    pos += v.size();
  }
}

namespace {
std::uint64_t spread3(std::uint64_t v) {   // 21 bits -> every third bit
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<Index> morton_order(const std::vector<Vec3>& x, double cell_size) {
  const std::size_t n = x.size();
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  Vec3 mn = x[0];
  for (const auto& p : x) mn = mn.cwiseMin(p);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 c = (x[i] - mn) / cell_size;
    key[i] = spread3(static_cast<std::uint64_t>(c.x())) | spread3(static_cast<std::uint64_t>(c.y())) << 1 |
             spread3(static_cast<std::uint64_t>(c.z())) << 2;
  }
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return key[a] < key[b]; });
  return order;
}

}  // namespace dem
