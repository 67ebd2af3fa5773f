#pragma once
// Cell-list binning: a counting sort of particles into a uniform grid
// (integer atomics for the counts, parallel_scan for the offsets) whose order
// inside each cell is then made deterministic by sorting each cell's slice by
// particle index. Label family: dpm::binning.
#include <Kokkos_Core.hpp>

#include "laws/vec.hpp"

namespace dpm {

template <int D>
struct CellGrid {
  double cell = 1.0;
  double inv_cell = 1.0;
  int n[3] = {1, 1, 1};
  KOKKOS_INLINE_FUNCTION int coord(double x, int k) const {
    int c = static_cast<int>(x * inv_cell);
    return c < 0 ? 0 : (c >= n[k] ? n[k] - 1 : c);
  }
  KOKKOS_INLINE_FUNCTION int index(int i, int j, int l) const { return (l * n[1] + j) * n[0] + i; }
  int cells() const { return n[0] * n[1] * n[2]; }
};

// Cells at least min_cell wide (the largest interaction range), so that a
// 3^D stencil holds every partner. One extra cell per axis takes particles
// pressed slightly beyond a far wall.
template <int D>
inline CellGrid<D> make_cell_grid(const double* length, double min_cell) {
  CellGrid<D> g;
  g.cell = min_cell;
  g.inv_cell = 1.0 / min_cell;
  for (int k = 0; k < D; ++k) g.n[k] = static_cast<int>(length[k] * g.inv_cell) + 1;
  return g;
}

template <class Space>
struct CellList {
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> cell_of;     // cell of each particle
  Kokkos::View<int*, mem> cell_start;  // [cells + 1]
  Kokkos::View<int*, mem> sorted;      // particle indices by cell, ascending inside a cell
  Kokkos::View<int*, mem> fill;        // scratch counters
  std::size_t bytes() const {
    return (cell_of.span() + cell_start.span() + sorted.span() + fill.span()) * sizeof(int);
  }
};

// The pieces of bin_particles, for kernels that bin while they do other work
// per particle or per cell (kernels/coupling.hpp). Between two binnings the
// counters cl.fill are all 0 (zero when allocated, reset by the offsets and
// the per-cell order): a binning needs no separate fill of its counters.
//   1. per particle i: cell_of(i) = c, atomic_increment(fill(c))
//   2. bin_offsets: cell_start, counters back to 0
//   3. bin_slots: each particle into its cell's slice (atomic slots)
//   4. per cell c: order_cell(sorted, start(c), start(c + 1)); fill(c) = 0
template <class Space>
void size_cell_list(CellList<Space>& cl, long n, int nc) {
  using mem = typename Space::memory_space;
  if (static_cast<long>(cl.cell_of.extent(0)) != n) {
    cl.cell_of = Kokkos::View<int*, mem>("dpm::binning::cell_of", n);
    cl.sorted = Kokkos::View<int*, mem>("dpm::binning::sorted", n);
  }
  if (static_cast<int>(cl.cell_start.extent(0)) != nc + 1) {
    cl.cell_start = Kokkos::View<int*, mem>("dpm::binning::cell_start", nc + 1);
    cl.fill = Kokkos::View<int*, mem>("dpm::binning::fill", nc);  // zero: the invariant above
  }
}
template <class Space>
void bin_offsets(const CellList<Space>& cl, int nc) {
  auto fill = cl.fill;
  auto cell_start = cl.cell_start;
  Kokkos::parallel_scan(
      "dpm::binning::offsets", Kokkos::RangePolicy<Space>(0, nc + 1),
      KOKKOS_LAMBDA(const int c, int& acc, const bool final) {
        const int cnt = c < nc ? fill(c) : 0;
        if (final) {
          cell_start(c) = acc;
          if (c < nc) fill(c) = 0;  // the counters of bin_slots
        }
        acc += cnt;
      });
}
template <class Space>
void bin_slots(const CellList<Space>& cl, long n) {
  auto fill = cl.fill;
  auto cell_start = cl.cell_start;
  auto cell_of = cl.cell_of;
  auto sorted = cl.sorted;
  Kokkos::parallel_for(
      "dpm::binning::fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long i) {
        const int c = cell_of(i);
        const int slot = Kokkos::atomic_fetch_add(&fill(c), 1);
        sorted(cell_start(c) + slot) = static_cast<int>(i);
      });
}
// The slice [lo, hi) of one cell in ascending particle order (insertion
// sort: cells hold a few particles).
template <class Sorted>
KOKKOS_INLINE_FUNCTION void order_cell(const Sorted& sorted, int lo, int hi) {
  for (int a = lo + 1; a < hi; ++a) {
    const int key = sorted(a);
    int b = a - 1;
    while (b >= lo && sorted(b) > key) {
      sorted(b + 1) = sorted(b);
      --b;
    }
    sorted(b + 1) = key;
  }
}

// Grid: CellGrid<D>, or any grid with coord(x, axis), index(i, j, l) and
// cells() (the gas cells of kernels/coupling.hpp).
template <class Space, int D, class XView, class Grid>
void bin_particles(const XView& x, long n, const Grid& grid, CellList<Space>& cl) {
  const int nc = grid.cells();
  size_cell_list(cl, n, nc);
  auto cell_of = cl.cell_of;
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto fill = cl.fill;
  Kokkos::parallel_for(
      "dpm::binning::count", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long i) {
        const int cx = grid.coord(x(i, 0), 0);
        const int cy = grid.coord(x(i, 1), 1);
        const int cz = D == 3 ? grid.coord(x(i, D - 1), 2) : 0;
        const int c = grid.index(cx, cy, cz);
        cell_of(i) = c;
        Kokkos::atomic_increment(&fill(c));
      });
  bin_offsets(cl, nc);
  bin_slots(cl, n);
  Kokkos::parallel_for(
      "dpm::binning::order", Kokkos::RangePolicy<Space>(0, nc), KOKKOS_LAMBDA(const int c) {
        order_cell(sorted, cell_start(c), cell_start(c + 1));
        fill(c) = 0;
      });
}

}  // namespace dpm
