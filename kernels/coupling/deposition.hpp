#pragma once
// Deposition of the particles onto the gas grid (thesis ch. 3 §6): the
// particles binned into the gas cells and the void fraction of every cell.
// Label family: dpm::coupling.
//
// Determinism: the void fraction is summed in fixed point, as integers
// (per-thread rows on the host, atomics on a GPU), which do not depend on
// the order; no atomics on doubles, so the same bits on any thread count
// and on a GPU (docs/architecture.md, "Determinism").
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {
// Steps 1 and 2a: the particles binned into the gas cells (cl, stable
// order inside a cell: kernels/common/binning.hpp) and the void fraction per gas
// cell: 2-D the exact disc-cell areas (eqs 3.5-3.7) converted by eq 3.8,
// 3-D the sphere-cell volumes of eqs 3.9-3.10 over the cell volume
// dx dy depth. Cells below `floor` are raised to it; the return value
// counts them. f.solid holds the particle area or volume of each cell.
//
// Each particle adds its share to the cells it overlaps, in the pass that
// bins it (one pass over the particles, no candidate search). The shares
// are summed as integers: a share is rounded to a multiple of 2^-50 of the
// cell's area (volume) and added to its chunk's row of sums (a plain add on
// the host, an integer atomic on a GPU: kernels/common/binning.hpp), and integer
// sums do not depend on their order, so the result is the same bits on any
// thread count and on a GPU (docs/architecture.md: no floating-point atomics). The
// rounding is at most 4.4e-16 of the cell per share, below the round-off
// of a floating-point sum of the same shares; a cell can hold 16,384 times
// its own volume before the unsigned 64-bit sum would overflow (unsigned:
// Kokkos' atomics add it with one instruction, a signed long long with a
// compare-and-swap loop). The per-cell pass
// that orders each cell's particles turns the sums into void fractions and
// leaves the sums 0 for the next deposit. Four kernels in all.
constexpr double kSolidScale = 1125899906842624.0;  // 2^50
template <class Space, int D, class Layout>
long bin_and_deposit(const ParticleViews<Space, D, Layout>& p, const CouplingGrid& g, double floor, GasFields<Space>& f,
                     CellList<Space>& cl) {
  const long n = p.size();
  const int nc = g.cells();
  size_cell_list(cl, n, nc);
  auto x = p.x;
  auto rad = p.radius;
  auto eps = f.eps;
  auto solid = f.solid;
  auto fixed = f.solid_fixed;
  auto cell_of = cl.cell_of;
  auto counts = cl.counts;
  auto start = cl.cell_start;
  auto sorted = cl.sorted;
  const BinChunks ch = bin_chunks<Space>(n);
  const CouplingGrid G = g;
  const double measure = D == 2 ? g.dx * g.dy : g.dx * g.dy * g.depth;  // of a cell
  const double to_fixed = kSolidScale / measure;
  Kokkos::parallel_for(
      "dpm::coupling::bin_and_shares", Kokkos::RangePolicy<Space>(0, ch.chunks), KOKKOS_LAMBDA(const long t) {
        // the row of sums of this chunk: a plain add on the host, an atomic on a GPU
        auto add = [&](int c, double share) {
          const unsigned long long q =
              static_cast<unsigned long long>(share * to_fixed + 0.5);  // share > 0: to nearest
          if (bins_in_chunks<Space>()) fixed(t, c) += q;
          else Kokkos::atomic_add(&fixed(0, c), q);
        };
        for (long ii = ch.lo(t); ii < ch.hi(t); ++ii) {
          const int a = static_cast<int>(ii);
          const double r = rad(a), px = x(a, 0), py = x(a, 1);
          const int c = G.cell(G.cell_i(px), G.cell_j(py));  // the bin: the cell of the centre
          cell_of(a) = c;
          bin_count<Space>(counts, t, c);
          // the cells the particle's bounding square touches (clamped: a
          // particle pressed beyond a wall counts in the edge cells)
          const int i0 = G.cell_i(px - r), i1 = G.cell_i(px + r), j0 = G.cell_j(py - r), j1 = G.cell_j(py + r);
          if (i1 - i0 <= 1 && j1 - j0 <= 1) {
            // at most one line x = i0 dx and one y = j0 dy crossed (a
            // particle smaller than the cells): the two or four shares at once
            const bool sx = i1 > i0, sy = j1 > j0;
            double sh[2][2];
            if (D == 2) disc_cross_areas(r, i0 * G.dx - px, j0 * G.dy - py, sx, sy, sh);
            else sphere_cross_volumes(r, i0 * G.dx - px, j0 * G.dy - py, sx, sy, sh);
            for (int q = 0; q <= (sy ? 1 : 0); ++q)
              for (int pp = 0; pp <= (sx ? 1 : 0); ++pp)
                if (sh[pp][q] > 0.0) add(G.cell(i0 + pp, j0 + q), sh[pp][q]);
            continue;
          }
          for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
              // a particle larger than the cells: each cell's share by itself
              const double x0 = (i - 1) * G.dx, x1 = i * G.dx, y0 = (j - 1) * G.dy, y1 = j * G.dy;
              const double share = D == 2 ? disc_rectangle_area(r, px, py, x0, x1, y0, y1)
                                          : sphere_cell_volume(r, px, py, x0, x1, y0, y1);
              if (share > 0.0) add(G.cell(i, j), share);
            }
        }
      });
  bin_offsets(cl, nc);
  bin_slots(cl, ch);
  long clipped = 0;
  const int rows = static_cast<int>(fixed.extent(0));
  Kokkos::parallel_reduce(
      "dpm::coupling::order_and_void_fraction", Kokkos::RangePolicy<Space>(0, nc),
      KOKKOS_LAMBDA(const int c, long& clip) {
        order_cell(sorted, start(c), start(c + 1));
        clear_counts(counts, c);
        unsigned long long sum = 0;
        for (int t = 0; t < rows; ++t) {
          sum += fixed(t, c);
          fixed(t, c) = 0;
        }
        const double fraction = static_cast<double>(sum) / kSolidScale;
        solid(c) = fraction * measure;
        double e = D == 2 ? void_fraction_3d_from_2d(1.0 - fraction) : 1.0 - fraction;
        if (e < floor) {
          e = floor;
          ++clip;
        }
        eps(c) = e;
      },
      clipped);
  return clipped;
}

}  // namespace dpm
