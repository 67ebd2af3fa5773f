#pragma once
// One sample of the tracking statistics (core/scene/statistics_spec.hpp,
// kind = "tracking"; docs/output.md): the analysis of a positron emission
// particle tracking experiment (thesis ch. 8 §4) with every particle, or
// every particle of a chosen set, as a tracer. The particles are binned by
// the cell of their centre on an nx x ny grid over a region of the x-y plane
// (all depths together in 3-D), and per cell the sums of
//   q = 0          particle-samples (the occupancy: the time each spent there)
//   q = 1, 2       v_x, v_y (number-weighted: each sample of a tracer counts once)
//   q = 3, 4       |v|, |v|^2 (the speed of all D components)
//   q = 5 .. 4 + B the speed histogram: samples with |v| in bin b of B over [0, speed_max]
//   q = 5 + B      samples with |v| >= speed_max
// A particle adds to its cell only, in the order sample, then particle index
// within its cell (the binning's order): the same bits on any thread count
// and backend. Label family: dpm::statistics.
#include <Kokkos_Core.hpp>

#include <string>
#include <vector>

#include "kernels/common/binning.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/laws/vec.hpp"
#include "kernels/statistics/eulerian.hpp"

namespace dpm {

// The quantities per cell of a tracking statistic with B speed bins.
KOKKOS_INLINE_FUNCTION int tracking_quantities(int bins) { return 6 + bins; }

// The position of `id` among the `n` ascending ids of `ids`, -1 when absent.
template <class IdView>
KOKKOS_INLINE_FUNCTION long id_position(const IdView& ids, long n, long id) {
  long lo = 0, hi = n;
  while (lo < hi) {
    const long mid = (lo + hi) / 2;
    if (ids(mid) < id) lo = mid + 1;
    else hi = mid;
  }
  return lo < n && ids(lo) == id ? lo : -1;
}

// Ascending particle ids (core/scene/statistics_spec.hpp, tracer_spec.hpp)
// as a device view, for id_position and tracked.
template <class Space>
Kokkos::View<long*, typename Space::memory_space> device_ids(const std::vector<long>& ids, const char* label) {
  Kokkos::View<long*, typename Space::memory_space> v(std::string(label), ids.size());
  auto h = Kokkos::create_mirror_view(v);
  for (size_t k = 0; k < ids.size(); ++k) h(k) = ids[k];
  Kokkos::deep_copy(v, h);
  return v;
}

// Whether `id` is among the `n` ascending ids of `ids` (n = 0: every particle).
template <class IdView>
KOKKOS_INLINE_FUNCTION bool tracked(const IdView& ids, long n, long id) {
  return n == 0 || id_position(ids, n, id) >= 0;
}

// Bins the particles into the grid (cl) and adds one sample's sums to
// `sums` (cells nx ny x tracking_quantities(bins)), counting the particles
// whose id is in `ids` (ascending; empty: all).
template <class Space, int D, class Layout>
void tracking_sample(const ParticleViews<Space, D, Layout>& p, const StatisticsGrid& grid, int bins, double speed_max,
                     const Kokkos::View<long*, typename Space::memory_space>& ids, CellList<Space>& cl,
                     const Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space>& sums) {
  const long n = p.size();
  bin_particles<Space, D>(p.x, n, grid, cl);
  auto start = cl.cell_start;
  auto sorted = cl.sorted;
  auto v = p.v;
  auto id = p.id;
  const long nids = static_cast<long>(ids.extent(0));
  const double per_bin = bins / speed_max;
  const int cells = grid.nx * grid.ny;
  Kokkos::parallel_for(
      "dpm::statistics::tracking", Kokkos::RangePolicy<Space>(0, cells), KOKKOS_LAMBDA(const int c) {
        for (int k = start(c); k < start(c + 1); ++k) {
          const int i = sorted(k);
          if (!tracked(ids, nids, id(i))) continue;
          double v2 = 0.0;
          for (int d = 0; d < D; ++d) v2 += v(i, d) * v(i, d);
          const double speed = sqrt_(v2);
          sums(c, 0) += 1.0;
          sums(c, 1) += v(i, 0);
          sums(c, 2) += v(i, 1);
          sums(c, 3) += speed;
          sums(c, 4) += v2;
          const double b = speed * per_bin;  // (a NaN speed is refused by the ledger before it is sampled)
          sums(c, 5 + (b < bins ? static_cast<int>(b) : bins)) += 1.0;
        }
      });
}

}  // namespace dpm
