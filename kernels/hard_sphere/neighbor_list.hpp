#pragma once
// The hard-sphere neighbour list (thesis ch. 2 §2.4, Figs 2.7 and 6.1):
// particle j is in i's list when |x_j,k - x_i,k| < D_nblist (R_i + R_j) / 2
// on every axis at the build, i.e. in the square (cube) of side D_nblist
// times the pair's mean diameter. For one size this is the thesis' square of
// D_nblist D_p; for a mixture each pair kind gets its own cut-off (the two
// cut-offs of Fig 6.1 for a binary mixture). The list is symmetric and
// stored in CSR form. A pair outside the list cannot touch before some
// particle has moved, on some axis, by half the list margin
// (D_nblist / 2 - 1)(R_i + R_j), which is what the stepper tracks
// (core/steppers/hard_sphere_stepper.hpp). Label family: dpm::hard_sphere.
#include <Kokkos_Core.hpp>

#include <algorithm>

#include "kernels/common/binning.hpp"
#include "kernels/common/compaction.hpp"
#include "kernels/common/particle_views.hpp"

namespace dpm {
template <class Space, int D>
struct HardSphereList {
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> offset;   // [N + 1]
  Kokkos::View<int*, mem> partner;  // particle indices, ascending per particle
  Kokkos::View<float*, mem> gap;    // per entry: |x_i - x_j| - (R_i + R_j) at the build, rounded down (list_gap)
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> x_build;  // positions at the build
  Kokkos::View<int*, mem> counts;                               // [N], entries per particle (scratch of the build)
  Kokkos::View<int*, mem> scratch;                              // [N * capacity], the build's entries before sorting
  Kokkos::View<double * [D + 1], Kokkos::LayoutRight, mem>
      cell_xr;        // [N], positions and radii in the cell list's order (build scratch)
  int capacity = 16;  // entries per particle in `scratch`; grows when a build needs more
  long entries = 0;   // the list's entries (both directions of each pair)
  std::size_t bytes() const {
    return (offset.span() + partner.span() + counts.span() + scratch.span()) * sizeof(int) +
           gap.span() * sizeof(float) + (x_build.span() + cell_xr.span()) * sizeof(double);
  }
};

// ---- neighbour list ------------------------------------------------------

// Calls f(j) for every j != i inside i's neighbour square: |x_j,k - x_i,k| <
// half_side (R_i + R_j) on every axis. Fixed order (stencil cells in index
// order, ascending index inside a cell); the cells must be at least
// half_side * 2 R_max wide. Host only: the overlap report of a failed step
// (core/steppers/hard_sphere_stepper.hpp) calls it on host copies.
template <int D, class XView, class RView, class CellStart, class Sorted, class F>
inline void for_each_in_square(const int i, const XView& x, const RView& r, const double half_side,
                               const CellGrid<D>& grid, const CellStart& cell_start, const Sorted& sorted, F&& f) {
  double xi[D];
  for (int k = 0; k < D; ++k) xi[k] = x(i, k);
  for_each_stencil_cell<D>(grid, xi, [&](const int c) {
    for (int q = cell_start(c); q < cell_start(c + 1); ++q) {
      const int j = sorted(q);
      if (j == i) continue;
      const double h = half_side * (r(i) + r(j));
      bool in = true;
      for (int k = 0; k < D; ++k) {
        const double d = x(j, k) - x(i, k);
        if (!(d < h && -d < h)) in = false;
      }
      if (in) f(j);
    }
  });
}

// Calls g(q, j) for every particle j = sorted(q) != i in the block of cells that the square
// of half side half_side (R_i + r_max) around x_i covers (r_max: the largest
// radius; the reach is widened by a relative 1e-9 so that no rounding of
// x_i -/+ reach drops a cell), for cells of any width, in the order of the
// 3^D stencil (z, then y, then x, ascending index inside a cell). The cells
// of one row (consecutive x) are one contiguous range of `sorted`, so a row
// costs one loop whatever the cell width. With cells 2/3 as wide as the
// reach H = half_side 2 R_max (one size), the block spans about 2.67 H per
// axis instead of the 3 H of the stencil of cells H wide.
template <int D, class XView, class RView, class CellStart, class Sorted, class G>
KOKKOS_INLINE_FUNCTION void for_each_in_block(const int i, const XView& x, const RView& r, const double half_side,
                                              const double r_max, const CellGrid<D>& grid, const CellStart& cell_start,
                                              const Sorted& sorted, G&& g) {
  const double reach = half_side * (r(i) + r_max) * (1.0 + 1e-9);
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < D; ++k) {
    lo[k] = grid.coord(x(i, k) - reach, k);
    hi[k] = grid.coord(x(i, k) + reach, k);
  }
  for (int l = lo[2]; l <= hi[2]; ++l)
    for (int jy = lo[1]; jy <= hi[1]; ++jy) {
      const int q1 = cell_start(grid.index(hi[0], jy, l) + 1);
      for (int q = cell_start(grid.index(lo[0], jy, l)); q < q1; ++q) {
        const int j = sorted(q);
        if (j != i) g(q, j);
      }
    }
}

// |x_j,k - x_i,k| < half_side (R_i + R_j) on every axis (without branches).
template <int D, class XView, class RView>
KOKKOS_INLINE_FUNCTION bool in_square(const int i, const int j, const XView& x, const RView& r,
                                      const double half_side) {
  const double h = half_side * (r(i) + r(j));
  bool in = true;
  for (int k = 0; k < D; ++k) {
    const double d = x(j, k) - x(i, k);
    in = in & (d < h) & (-d < h);
  }
  return in;
}

// The same set as for_each_in_square, for cells of any width (see
// for_each_in_block).
template <int D, class XView, class RView, class CellStart, class Sorted, class F>
KOKKOS_INLINE_FUNCTION void for_each_near(const int i, const XView& x, const RView& r, const double half_side,
                                          const double r_max, const CellGrid<D>& grid, const CellStart& cell_start,
                                          const Sorted& sorted, F&& f) {
  for_each_in_block<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, [&](int, int j) {
    if (in_square<D>(i, j, x, r, half_side)) f(j);
  });
}

// The squared centre distance of particles i and j (the list's gaps, the
// overlap checks of kernels/hard_sphere/overlap_checks.hpp).
template <int D, class XV>
KOKKOS_INLINE_FUNCTION double distance2(const XV& x, int i, int j) {
  double d2 = 0.0;
  for (int k = 0; k < D; ++k) {
    const double d = x(j, k) - x(i, k);
    d2 += d * d;
  }
  return d2;
}

// A list pair's gap at the build, as a float no larger than the double
// gap d (|x_i - x_j| - R_i - R_j): lowered by 1e-6 |d| before the rounding
// to float (relative error at most 6e-8), so that the float never exceeds
// d. Four bytes per entry, as the partner index.
KOKKOS_INLINE_FUNCTION float list_gap(double d) { return static_cast<float>(d - 1.0e-6 * (d < 0.0 ? -d : d)); }

// Whether a list pair is certainly apart: its gap at the build exceeds
// what the two particles' moves since then can close, `closing` (the sum
// of their bounds: HardSphereRecords' reach), plus `slack`. By the
// triangle inequality the pair's distance is then above R_i + R_j + slack.
// The slack (pair_skip_slack) covers the round-off of the gap and of the
// bounds, and of the predictions the skip replaces. A NaN bound never skips.
KOKKOS_INLINE_FUNCTION bool certainly_apart(float gap, double closing, double slack) {
  return static_cast<double>(gap) > closing + slack;
}
// 1e-9 of the largest box side: the round-off of positions in the box, of
// distances and of a collision time's bound is about 1e-15 of it.
inline double pair_skip_slack(const double* length) {
  double l = 0.0;
  for (int k = 0; k < 3; ++k) l = length[k] > l ? length[k] : l;
  return 1.0e-9 * l;
}

// The pieces of build_hard_sphere_list, in the order it calls them.
namespace hard_sphere_list_build {

// The list's per-particle arrays, (re)allocated when n changed.
template <class Space, int D>
void arrays(long n, HardSphereList<Space, D>& nl) {
  using mem = typename Space::memory_space;
  if (nl.offset.extent(0) != static_cast<size_t>(n + 1)) {
    nl.offset = Kokkos::View<int*, mem>("dpm::hard_sphere::offset", n + 1);
    nl.x_build = Kokkos::View<double* [D], Kokkos::LayoutRight, mem>("dpm::hard_sphere::x_build", n);
    nl.counts = Kokkos::View<int*, mem>("dpm::hard_sphere::counts", n);
    nl.scratch = Kokkos::View<int*, mem>();
  }
  if (nl.scratch.extent(0) != static_cast<size_t>(n) * nl.capacity)
    nl.scratch = Kokkos::View<int*, mem>("dpm::hard_sphere::list_scratch", static_cast<size_t>(n) * nl.capacity);
}

// The search: every particle's candidates into its scratch row (branch-free:
// a candidate outside the square is overwritten by the next), its entries
// counted.
template <class Space, int D, class XView, class RView>
void search(const XView& x, const RView& r, long n, double half_side, double r_max, const CellGrid<D>& grid,
            const CellList<Space>& cl, const HardSphereList<Space, D>& nl) {
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto scratch = nl.scratch;
  auto counts = nl.counts;
  const int cap = nl.capacity;
  const Rows<const double, D + 1> xr(nl.cell_xr);
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_search", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const long row = ii * cap;
        double xi[D];
        for (int k = 0; k < D; ++k) xi[k] = x(i, k);
        const double ri = r(i);
        int cnt = 0;
        for_each_in_block<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, [&](int q, int j) {
          // in_square(i, j) from the cell-ordered copy
          const double h = half_side * (ri + xr(q, D));
          bool in = true;
          for (int k = 0; k < D; ++k) {
            const double d = xr(q, k) - xi[k];
            in = in & (d < h) & (-d < h);
          }
          scratch(row + (cnt < cap ? cnt : cap - 1)) = j;  // kept when inside
          cnt += in ? 1 : 0;
        });
        counts(i) = cnt;
      });
}

// The offsets; returns the most entries of a particle and sets `total`.
template <class Space, int D>
int offsets(long n, const HardSphereList<Space, D>& nl, int& total) {
  auto offset = nl.offset;
  auto counts = nl.counts;
  int most = 0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::list_most", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, int& m) {
        if (counts(i) > m) m = counts(i);
      },
      Kokkos::Max<int>(most));
  Kokkos::parallel_scan(
      "dpm::hard_sphere::list_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        const int c = i < n ? counts(i) : 0;
        if (final) offset(i) = acc;
        acc += c;
      });
  total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(offset, n));
  return most;
}

// The fill: each particle's entries in ascending order, from its scratch
// row, or from a second search when the row was full.
template <class Space, int D, class XView, class RView>
void fill(const XView& x, const RView& r, long n, double half_side, double r_max, const CellGrid<D>& grid,
          const CellList<Space>& cl, const HardSphereList<Space, D>& nl) {
  auto offset = nl.offset;
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto scratch = nl.scratch;
  auto partner = nl.partner;
  auto gap = nl.gap;
  auto x_build = nl.x_build;
  const int cap = nl.capacity;
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const int lo = offset(i), cnt = offset(i + 1) - lo;
        int e = lo;
        auto insert = [&](int j) {  // insertion in ascending order
          int b = e - 1;
          while (b >= lo && partner(b) > j) {
            partner(b + 1) = partner(b);
            --b;
          }
          partner(b + 1) = j;
          ++e;
        };
        if (cnt < cap) {  // (at cnt == cap the last slot may hold a candidate outside the square)
          // the entries are distinct: each goes to its rank (branch-free,
          // vectorisable; cheaper than insertion for tens of entries)
          const int* row = &scratch(ii * cap);
          for (int q = 0; q < cnt; ++q) {
            const int j = row[q];
            int rank = 0;
            for (int u = 0; u < cnt; ++u) rank += row[u] < j ? 1 : 0;
            partner(lo + rank) = j;
          }
        } else for_each_near<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, insert);
        for (int q = lo; q < lo + cnt; ++q) {
          const int j = partner(q);
          gap(q) = list_gap(sqrt_(distance2<D>(x, i, j)) - (r(i) + r(j)));
        }
        for (int k = 0; k < D; ++k) x_build(i, k) = x(i, k);
      });
}

}  // namespace hard_sphere_list_build

// Builds the list; `half_side` = D_nblist / 2 (the square's half side in
// units of R_i + R_j), r_max the largest radius; any cell width (2/3 of the
// reach is fastest here). One search per particle: its entries go
// (without branches) to a scratch row of nl.capacity entries, which the
// fill pass then sorts into the CSR list; a particle with capacity entries or
// more is searched again by the fill pass, and the capacity grows for the
// next build. Entries of each particle are sorted by index (insertion sort:
// a list holds tens of entries), so the list depends neither on the cell size
// nor on the capacity.
template <class Space, int D, class XView, class RView>
void build_hard_sphere_list(const XView& x, const RView& r, long n, double half_side, double r_max,
                            const CellGrid<D>& grid, const CellList<Space>& cl, HardSphereList<Space, D>& nl) {
  namespace b = hard_sphere_list_build;
  using mem = typename Space::memory_space;
  b::arrays(n, nl);
  // positions and radii in cell order: the search reads its candidates in
  // sequence instead of by index
  copy_in_cell_order<Space, D>(x, r, n, cl, nl.cell_xr);
  b::search<Space, D>(x, r, n, half_side, r_max, grid, cl, nl);
  int total = 0;
  const int most = b::offsets(n, nl, total);
  if (nl.partner.extent(0) < static_cast<size_t>(total) || nl.partner.extent(0) > 2 * static_cast<size_t>(total) + 64) {
    nl.partner = Kokkos::View<int*, mem>("dpm::hard_sphere::partner", total + total / 8 + 16);
    nl.gap = Kokkos::View<float*, mem>("dpm::hard_sphere::gap", total + total / 8 + 16);
  }
  b::fill<Space, D>(x, r, n, half_side, r_max, grid, cl, nl);
  nl.entries = total;
  nl.capacity = grown_row_capacity(nl.capacity, most, total, n);
}

namespace hard_sphere_list_update {

// One row of the updated list (update_hard_sphere_list): put(j, gap) for
// each of its entries in ascending order.
template <class Space, int D, class XView, class RView>
struct Rows {
  using mem = typename Space::memory_space;
  XView x;
  RView r;
  Kokkos::View<int*, mem> from, map, old_offset, old_partner;
  Kokkos::View<float*, mem> old_gap;
  bool identity = false;
  int first_new = 0, n = 0;
  double half_side = 0;
  template <class Put>
  KOKKOS_INLINE_FUNCTION void row(const int q, Put&& put) const {
    if (q < first_new) {
      const int i = from(q);
      for (int o = old_offset(i); o < old_offset(i + 1); ++o) {
        const int p = old_partner(o);
        const int to = identity ? p : map(p);
        if (to >= 0) put(to, old_gap(o));
      }
      for (int j = first_new; j < n; ++j)
        if (in_square<D>(q, j, x, r, half_side)) put(j, fresh_gap(q, j));
    } else {
      for (int j = 0; j < n; ++j)
        if (j != q && in_square<D>(q, j, x, r, half_side)) put(j, fresh_gap(q, j));
    }
  }
  KOKKOS_INLINE_FUNCTION float fresh_gap(int q, int j) const {
    return list_gap(sqrt_(distance2<D>(x, q, j)) - (r(q) + r(j)));
  }
};

}  // namespace hard_sphere_list_update

// The list carried through a change of the particle set (z,
// kernels/common/compaction.hpp: removed particles dropped, the survivors
// renamed in their order, new particles at [z.kept, z.n_new)) without a
// search: a survivor keeps its entries (renamed, those of removed partners
// dropped), its gaps and its build position, and gains the new particles in
// its square at the positions x now; a new particle's row is every particle
// in its square now, its build position where it is. Partners stay
// ascending (the map keeps the order, new particles come last). The list
// stays valid for the stepper's displacement rule: a survivor has moved at
// least as far since its own build as since now, so a pair of a survivor
// and a new particle outside the list cannot touch before one of the two
// has moved half the margin since its build. O(n f + entries) for f new
// particles; the rebuild's search is what a feed of one particle per step
// would otherwise cost (docs/performance.md).
template <class Space, int D, class XView, class RView>
void update_hard_sphere_list(const XView& x, const RView& r, const ParticleResize<Space>& z, double half_side,
                             HardSphereList<Space, D>& nl) {
  using mem = typename Space::memory_space;
  const long n = z.n_new, kept = z.kept;
  HardSphereList<Space, D> out;
  out.capacity = nl.capacity;
  out.cell_xr = nl.cell_xr;
  out.offset = Kokkos::View<int*, mem>("dpm::hard_sphere::offset", n + 1);
  out.counts = Kokkos::View<int*, mem>("dpm::hard_sphere::counts", n);
  out.x_build = Kokkos::View<double* [D], Kokkos::LayoutRight, mem>(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::hard_sphere::x_build"), n);
  hard_sphere_list_update::Rows<Space, D, XView, RView> rows;
  rows.x = x;
  rows.r = r;
  rows.map = z.map;
  rows.identity = z.map.extent(0) == 0;
  rows.first_new = static_cast<int>(kept);
  rows.n = static_cast<int>(n);
  rows.half_side = half_side;
  rows.old_offset = nl.offset;
  rows.old_partner = nl.partner;
  rows.old_gap = nl.gap;
  // the survivors' old rows: their old index, by the inverse of the map
  rows.from = Kokkos::View<int*, mem>(Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::hard_sphere::from"),
                                      kept > 0 ? kept : 1);
  {
    auto from = rows.from;
    auto map = z.map;
    const bool identity = rows.identity;
    Kokkos::parallel_for(
        "dpm::hard_sphere::list_inverse", Kokkos::RangePolicy<Space>(0, z.n_old), KOKKOS_LAMBDA(const long i) {
          const int to = identity ? static_cast<int>(i) : map(i);
          if (to >= 0) from(to) = static_cast<int>(i);
        });
  }
  auto counts = out.counts;
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_update_count", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long q) {
        int c = 0;
        rows.row(static_cast<int>(q), [&](int, float) { ++c; });
        counts(q) = c;
      });
  int total = 0;
  const int most = hard_sphere_list_build::offsets(n, out, total);
  out.partner = Kokkos::View<int*, mem>("dpm::hard_sphere::partner", total + total / 8 + 16);
  out.gap = Kokkos::View<float*, mem>("dpm::hard_sphere::gap", total + total / 8 + 16);
  auto offset = out.offset;
  auto partner = out.partner;
  auto gap = out.gap;
  auto x_build = out.x_build;
  auto old_build = nl.x_build;
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_update_fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long qq) {
        const int q = static_cast<int>(qq);
        int e = offset(q);
        rows.row(q, [&](int j, float g) {
          partner(e) = j;
          gap(e) = g;
          ++e;
        });
        for (int k = 0; k < D; ++k) x_build(q, k) = q < rows.first_new ? old_build(rows.from(q), k) : x(q, k);
      });
  out.entries = total;
  out.capacity = grown_row_capacity(nl.capacity, most, total, n);
  nl = out;  // (the scratch is sized again by the next build)
}

}  // namespace dpm
