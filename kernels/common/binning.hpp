#pragma once
// Cell-list binning: a counting sort of particles into a uniform grid, in
// ascending particle order inside each cell (deterministic: the same lists
// on any thread count and on a GPU). Label family: dpm::binning.
//
// The particles are taken in chunks (bin_chunks). On a host backend there is
// one chunk per thread, of consecutive particles, each with its own row of
// counters: the counts, the slots and the void-fraction sums of
// kernels/coupling/deposition.hpp are plain adds, with no locked instructions (which
// cost about half of the counting pass), and chunk t's particles of a cell
// follow chunk t-1's, so the cells come out in ascending order already. On a
// GPU every particle is a chunk of its own, the counters have one row and
// are updated with integer atomics; the per-cell pass then sorts each
// cell's slice by particle index.
#include <Kokkos_Core.hpp>

#include <algorithm>
#include <string>
#include <type_traits>

#include "kernels/common/host_device.hpp"
#include "kernels/laws/vec.hpp"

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

// Calls f(c) for every cell c of the 3^D stencil around the point xi (the
// cells next to xi's cell that exist), in ascending cell index: z, then y,
// then x. f may be a host lambda (a failure report) or a device one.
DPM_HOST_DEVICE_CALLBACK
template <int D, class F>
KOKKOS_INLINE_FUNCTION void for_each_stencil_cell(const CellGrid<D>& grid, const double* xi, F&& f) {
  const int cx = grid.coord(xi[0], 0), cy = grid.coord(xi[1], 1), cz = D == 3 ? grid.coord(xi[D - 1], 2) : 0;
  const int z0 = D == 3 ? (cz > 0 ? cz - 1 : 0) : 0;
  const int z1 = D == 3 ? (cz + 1 < grid.n[2] ? cz + 1 : cz) : 0;
  for (int l = z0; l <= z1; ++l)
    for (int jy = (cy > 0 ? cy - 1 : 0); jy <= (cy + 1 < grid.n[1] ? cy + 1 : cy); ++jy)
      for (int jx = (cx > 0 ? cx - 1 : 0); jx <= (cx + 1 < grid.n[0] ? cx + 1 : cx); ++jx) f(grid.index(jx, jy, l));
}

// The scratch row length of the next build of a list kept in per-particle
// rows (the hard-sphere and the soft-sphere lists): unchanged while every
// particle's entries fit (`most` < cap), else room for the most entries,
// unless a few particles have far more than the mean (a size mixture):
// those are searched twice rather than every particle given their room.
inline int grown_row_capacity(int cap, int most, long total, long n) {
  if (most < cap) return cap;
  const long mean = n > 0 ? (total + n - 1) / n : 0;
  return static_cast<int>(std::max<long>(cap, std::min<long>(most + most / 4 + 4, 3 * mean + 16)));
}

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

// Whether a backend bins in per-thread chunks (host memory) or per particle
// with atomics (a GPU).
template <class Space>
KOKKOS_INLINE_FUNCTION constexpr bool bins_in_chunks() {
  return std::is_same<typename Space::memory_space, Kokkos::HostSpace>::value;
}

// The chunks of a binning pass over n particles: chunk t holds particles
// [lo(t), hi(t)) and uses row t of the counters (row 0 for every chunk on a
// GPU).
struct BinChunks {
  long n = 0;
  long chunks = 1;
  KOKKOS_INLINE_FUNCTION long lo(long t) const { return t * n / chunks; }
  KOKKOS_INLINE_FUNCTION long hi(long t) const { return (t + 1) * n / chunks; }
};
// the rows of per-chunk counters of a backend
template <class Space>
int bin_rows() {
  return bins_in_chunks<Space>() ? std::max(1, static_cast<int>(Space().concurrency())) : 1;
}
template <class Space>
BinChunks bin_chunks(long n) {
  BinChunks b;
  b.n = n;
  b.chunks = std::max<long>(1, bins_in_chunks<Space>() ? std::min<long>(bin_rows<Space>(), n) : n);
  return b;
}

template <class Space>
struct CellList {
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> cell_of;                       // cell of each particle
  Kokkos::View<int*, mem> cell_start;                    // [cells + 1]
  Kokkos::View<int*, mem> sorted;                        // particle indices by cell, ascending inside a cell
  Kokkos::View<int**, Kokkos::LayoutRight, mem> counts;  // (row, cell): per-chunk counters, 0 between binnings
  std::size_t bytes() const {
    return (cell_of.span() + cell_start.span() + sorted.span() + counts.span()) * sizeof(int);
  }
};

// The pieces of bin_particles, for kernels that bin while they do other work
// per particle or per cell (kernels/coupling/deposition.hpp). Between two binnings the
// counters cl.counts are all 0 (zero when allocated, cleared by the per-cell
// pass): a binning needs no separate fill of its counters.
//   1. per chunk t, per particle i of it: cell_of(i) = c, bin_count(t, c)
//   2. bin_offsets: cell_start; each row's counter becomes its first slot
//   3. bin_slots: each particle into its cell's slice
//   4. per cell c: order_cell(sorted, start(c), start(c + 1)) and
//      clear_counts(c)
template <class Space>
void size_cell_list(CellList<Space>& cl, long n, int nc) {
  using mem = typename Space::memory_space;
  if (static_cast<long>(cl.cell_of.extent(0)) != n) {
    cl.cell_of = Kokkos::View<int*, mem>("dpm::binning::cell_of", n);
    cl.sorted = Kokkos::View<int*, mem>("dpm::binning::sorted", n);
  }
  const int rows = bin_rows<Space>();
  if (static_cast<int>(cl.cell_start.extent(0)) != nc + 1 || static_cast<int>(cl.counts.extent(0)) != rows) {
    cl.cell_start = Kokkos::View<int*, mem>("dpm::binning::cell_start", nc + 1);
    cl.counts = decltype(cl.counts)("dpm::binning::counts", rows, nc);  // zero: the invariant above
  }
}
// one particle of chunk t in cell c
template <class Space, class Counts>
KOKKOS_INLINE_FUNCTION void bin_count(const Counts& counts, long t, int c) {
  if (bins_in_chunks<Space>()) ++counts(t, c);
  else Kokkos::atomic_increment(&counts(0, c));
}
template <class Space>
void bin_offsets(const CellList<Space>& cl, int nc) {
  auto counts = cl.counts;
  auto cell_start = cl.cell_start;
  const int rows = static_cast<int>(counts.extent(0));
  Kokkos::parallel_scan(
      "dpm::binning::offsets", Kokkos::RangePolicy<Space>(0, nc + 1),
      KOKKOS_LAMBDA(const int c, int& acc, const bool final) {
        int cnt = 0;
        if (c < nc)
          for (int t = 0; t < rows; ++t) {
            const int k = counts(t, c);
            if (final) counts(t, c) = cnt;  // row t's first slot in the cell
            cnt += k;
          }
        if (final) cell_start(c) = acc;
        acc += cnt;
      });
}
template <class Space>
void bin_slots(const CellList<Space>& cl, const BinChunks& ch) {
  auto counts = cl.counts;
  auto cell_start = cl.cell_start;
  auto cell_of = cl.cell_of;
  auto sorted = cl.sorted;
  Kokkos::parallel_for(
      "dpm::binning::fill", Kokkos::RangePolicy<Space>(0, ch.chunks), KOKKOS_LAMBDA(const long t) {
        for (long i = ch.lo(t); i < ch.hi(t); ++i) {
          const int c = cell_of(i);
          const int slot = bins_in_chunks<Space>() ? counts(t, c)++ : Kokkos::atomic_fetch_add(&counts(0, c), 1);
          sorted(cell_start(c) + slot) = static_cast<int>(i);
        }
      });
}
// The slice [lo, hi) of one cell in ascending particle order (insertion
// sort: cells hold a few particles, and on a host backend they are in order
// already).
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
template <class Counts>
KOKKOS_INLINE_FUNCTION void clear_counts(const Counts& counts, int c) {
  for (int t = 0; t < static_cast<int>(counts.extent(0)); ++t) counts(t, c) = 0;
}

// Grid: CellGrid<D>, or any grid with coord(x, axis), index(i, j, l) and
// cells().
template <class Space, int D, class XView, class Grid>
void bin_particles(const XView& x, long n, const Grid& grid, CellList<Space>& cl) {
  const int nc = grid.cells();
  size_cell_list(cl, n, nc);
  const BinChunks ch = bin_chunks<Space>(n);
  auto cell_of = cl.cell_of;
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto counts = cl.counts;
  Kokkos::parallel_for(
      "dpm::binning::count", Kokkos::RangePolicy<Space>(0, ch.chunks), KOKKOS_LAMBDA(const long t) {
        for (long i = ch.lo(t); i < ch.hi(t); ++i) {
          const int cx = grid.coord(x(i, 0), 0);
          const int cy = grid.coord(x(i, 1), 1);
          const int cz = D == 3 ? grid.coord(x(i, D - 1), 2) : 0;
          const int c = grid.index(cx, cy, cz);
          cell_of(i) = c;
          bin_count<Space>(counts, t, c);
        }
      });
  bin_offsets(cl, nc);
  bin_slots(cl, ch);
  Kokkos::parallel_for(
      "dpm::binning::order", Kokkos::RangePolicy<Space>(0, nc), KOKKOS_LAMBDA(const int c) {
        order_cell(sorted, cell_start(c), cell_start(c + 1));
        clear_counts(counts, c);
      });
}

// The positions and radii in the binned order: row q of xr holds x and r of
// particle cl.sorted(q), so that a search over a cell's particles reads
// them in sequence (the neighbour-list builds). xr is (re)allocated to n
// rows when its size differs.
template <class Space, int D, class XView, class RView>
void copy_in_cell_order(const XView& x, const RView& r, long n, const CellList<Space>& cl,
                        Kokkos::View<double * [D + 1], Kokkos::LayoutRight, typename Space::memory_space>& xr) {
  if (xr.extent(0) != static_cast<size_t>(n))
    xr = Kokkos::View<double * [D + 1], Kokkos::LayoutRight, typename Space::memory_space>(
        Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("dpm::binning::cell_xr")), n);
  auto out = xr;
  auto sorted = cl.sorted;
  Kokkos::parallel_for(
      "dpm::binning::cell_xr", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long q) {
        const int j = sorted(q);
        for (int k = 0; k < D; ++k) out(q, k) = x(j, k);
        out(q, D) = r(j);
      });
}

}  // namespace dpm
