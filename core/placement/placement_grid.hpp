#pragma once
// The host-side helpers of the placement (core/placement/): a uniform grid
// over the domain holding particle indices, distances, and the scene file
// position of a species' placement for messages.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"

namespace dpm {

// Uniform grid over the domain holding particle indices, for the fill and
// the t = 0 overlap check. The cells are at least `cell_size` wide, and
// wider where a large domain would need more than kBaseCells + 4 cells per
// particle (a box of 1e3 m filled with 1 mm particles): the queries stay
// correct, with more particles per cell, and the grid's memory stays
// proportional to the particles.
struct PlacementGrid {
  static constexpr double kBaseCells = 1 << 20;
  int dim;
  double cell;
  int n[3];
  std::vector<std::vector<int>> cells;
  // `particles`: how many the grid will hold (-1: the scene's counts)
  PlacementGrid(const Scene& s, double cell_size, long particles = -1) : dim(s.dimension), cell(cell_size) {
    const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
    const double cap = kBaseCells + 4.0 * static_cast<double>(particles >= 0 ? particles : s.particle_count());
    if (!(cell > 0.0) || !std::isfinite(cell)) cell = std::max(L[0], L[1]);
    auto count = [&](double c) {
      double t = 1.0;
      for (int k = 0; k < dim; ++k) t *= std::max(1.0, std::ceil(L[k] / c));
      return t;
    };
    while (count(cell) > cap) cell *= 2.0;
    for (int k = 0; k < 3; ++k) n[k] = k < dim ? std::max(1, static_cast<int>(std::ceil(L[k] / cell))) : 1;
    cells.resize(static_cast<size_t>(n[0]) * n[1] * n[2]);
  }
  // the cell of coordinate x along axis k (clamped to the grid; 0 for NaN)
  int coord(double x, int k) const {
    const double c = std::floor(x / cell);
    return !(c >= 0.0) ? 0 : c >= n[k] - 1 ? n[k] - 1 : static_cast<int>(c);
  }
  size_t index(int i, int j, int l) const { return (static_cast<size_t>(l) * n[1] + j) * n[0] + i; }
  size_t index_of(const double* x) const {
    return index(coord(x[0], 0), coord(x[1], 1), dim == 3 ? coord(x[2], 2) : 0);
  }
  // calls f(j) for each stored particle within reach (reach cells around x)
  // until f returns true; returns whether it did
  template <class F>
  bool any_near(const double* x, int reach, F f) const {
    int c0 = coord(x[0], 0), c1 = coord(x[1], 1), c2 = dim == 3 ? coord(x[2], 2) : 0;
    int r2 = dim == 3 ? reach : 0;
    for (int l = std::max(0, c2 - r2); l <= std::min(n[2] - 1, c2 + r2); ++l)
      for (int j = std::max(0, c1 - reach); j <= std::min(n[1] - 1, c1 + reach); ++j)
        for (int i = std::max(0, c0 - reach); i <= std::min(n[0] - 1, c0 + reach); ++i)
          for (int q : cells[index(i, j, l)])
            if (f(q)) return true;
    return false;
  }
};

// |a - b|^2 over the first `dim` coordinates.
inline double distance2(const double* a, const double* b, int dim) {
  double d2 = 0.0;
  for (int k = 0; k < dim; ++k) d2 += (a[k] - b[k]) * (a[k] - b[k]);
  return d2;
}

// "file:line" of a species' placement table, for messages.
inline std::string placement_where(const Scene& s, size_t sp_index) {
  const long line = s.particles.species[sp_index].placement.line;
  return line > 0 ? s.path + ":" + std::to_string(line) : s.path;
}

}  // namespace dpm
