#pragma once
// The hard-sphere model's overlap checks at the end of a step (thesis ch. 2
// §2.3: hard spheres never overlap beyond round-off): list pairs and walls,
// and all pairs of the particles that moved far enough to have met a
// particle outside their list (a missed collision). Label family:
// dpm::hard_sphere.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/common/box.hpp"
#include "kernels/common/reduce.hpp"
#include "kernels/hard_sphere/neighbor_list.hpp"

namespace dpm {
// The overlap checks' pieces (list_overlaps, list_max_overlap,
// all_pair_overlap), beside distance2 of kernels/hard_sphere/neighbor_list.hpp:
// the pair's overlap as a fraction of the smaller diameter, "apart beyond
// round-off" (the overlap is <= 0, which a largest positive overlap
// ignores: the sqrt is skipped), and the overlap with wall w (2 axis +
// side) as a fraction of the diameter.
template <class RV>
KOKKOS_INLINE_FUNCTION double pair_overlap(const RV& r, int i, int j, double d2) {
  const double dmin = 2.0 * (r(i) < r(j) ? r(i) : r(j));
  return (r(i) + r(j) - sqrt_(d2)) / dmin;
}
template <class RV>
KOKKOS_INLINE_FUNCTION bool apart(const RV& r, int i, int j, double d2) {
  const double rs = r(i) + r(j);
  return d2 > (rs * rs) * (1.0 + 1e-12);
}
template <class XV, class RV>
KOKKOS_INLINE_FUNCTION double wall_overlap(const XV& x, const RV& r, int i, int w, const BoxGeometry& b) {
  const int axis = w / 2;
  const double gap = wall_gap(b, w, x(i, axis), x(i, wall_tangent_axis(w)));
  return (r(i) - gap) / (2.0 * r(i));
}

struct OverlapScan {
  double max_overlap = 0;                         // largest overlap / smaller diameter (walls: / diameter); 0 when none
  double touching_pairs = 0, touching_walls = 0;  // gaps below the tolerance
};

// Overlaps of the list pairs and of the walls, all particles at one time.
template <class Space, int D, class XV, class RV>
OverlapScan list_overlaps(const XV& x, const RV& r, const HardSphereList<Space, D>& nl, const BoxGeometry& box,
                          double touch_tol) {
  using mem = typename Space::memory_space;
  const long n = static_cast<long>(r.extent(0));
  auto off = nl.offset;
  auto partner = nl.partner;
  const BoxGeometry b = box;
  Kokkos::View<double**, mem> vals("dpm::hard_sphere::overlap_vals", n, 2);
  double mo = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::overlaps", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        double pc = 0.0, wc = 0.0;
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (j < i) continue;
          const double ov = pair_overlap(r, i, j, distance2<D>(x, i, j));
          if (ov > -touch_tol) pc += 1.0;
          if (ov > m) m = ov;
        }
        for (int w = 0; w < 2 * D; ++w) {
          const double ov = wall_overlap(x, r, i, w, b);
          if (ov > -touch_tol) wc += 1.0;
          if (ov > m) m = ov;
        }
        vals(i, 0) = pc;
        vals(i, 1) = wc;
      },
      Kokkos::Max<double>(mo));
  auto s = block_column_sums<Space>(vals);
  OverlapScan o;
  o.max_overlap = mo > 0.0 ? mo : 0.0;
  o.touching_pairs = s[0];
  o.touching_walls = s[1];
  return o;
}

// The largest overlap of list pairs and walls (list_overlaps without the
// touching counts): the per-step check.
template <class Space, int D, class XV, class RV>
double list_max_overlap(const XV& x, const RV& r, const HardSphereList<Space, D>& nl, const BoxGeometry& box) {
  const long n = static_cast<long>(r.extent(0));
  auto off = nl.offset;
  auto partner = nl.partner;
  const BoxGeometry b = box;
  double mo = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::max_overlap", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (j < i) continue;
          const double d2 = distance2<D>(x, i, j);
          if (apart(r, i, j, d2)) continue;
          const double ov = pair_overlap(r, i, j, d2);
          if (ov > m) m = ov;
        }
        for (int w = 0; w < 2 * D; ++w) {
          const double ov = wall_overlap(x, r, i, w, b);
          if (ov > m) m = ov;
        }
      },
      Kokkos::Max<double>(mo));
  return mo > 0.0 ? mo : 0.0;
}

// Largest pair overlap over all pairs that a particle moved by at least
// `moved` (on some axis, since the list build) takes part in, independent
// of the neighbour list (cell search over `grid`, any cell width, r_max the
// largest radius): the check for a collision the list missed. A pair outside
// the list has closed in by at least the list margin on some axis before it
// can touch, so one of the two has moved by half the margin: with `moved` a
// little below half the margin this is the largest overlap of all pairs
// outside the list (and of some list pairs, which list_max_overlap has
// checked), with moved = 0 the largest over all pairs.
template <class Space, int D, class XV, class RV>
double all_pair_overlap(const XV& x, const RV& r,
                        const Kokkos::View<double* [D], Kokkos::LayoutRight, typename Space::memory_space>& x_build,
                        double moved, double r_max, const CellGrid<D>& grid, const CellList<Space>& cl) {
  const long n = static_cast<long>(r.extent(0));
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  double mo = 0.0;
  // half side 1: every pair within R_i + R_j on each axis
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::all_overlaps", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        bool fast = false;
        for (int k = 0; k < D; ++k) {
          const double dk = x(i, k) - x_build(i, k);
          if (!(dk < moved && -dk < moved)) fast = true;
        }
        if (!fast) return;
        for_each_near<D>(i, x, r, 1.0, r_max, grid, cell_start, sorted, [&](int j) {
          const double d2 = distance2<D>(x, i, j);
          if (apart(r, i, j, d2)) return;
          const double ov = pair_overlap(r, i, j, d2);
          if (ov > m) m = ov;
        });
      },
      Kokkos::Max<double>(mo));
  return mo > 0.0 ? mo : 0.0;
}

}  // namespace dpm
