#pragma once
// One sample of a frame statistic (core/scene/statistics_spec.hpp, kind =
// "frame"; thesis Fig 6.7): each particle's mass in the region, and its mass
// again when it is of the chosen species, into the two columns of `vals`
// (N x 2), which the caller sums in fixed blocks (kernels/common/reduce.hpp):
// the same bits on any thread count. Label family: dpm::statistics.
#include <Kokkos_Core.hpp>

#include "kernels/common/particle_views.hpp"
#include "kernels/statistics/eulerian.hpp"

namespace dpm {

template <class Space, int D, class Layout>
void frame_masses(const ParticleViews<Space, D, Layout>& p, const StatisticsGrid& region, int species,
                  const Kokkos::View<double**, typename Space::memory_space>& vals) {
  auto x = p.x;
  auto mass = p.mass;
  auto sp = p.species;
  const StatisticsGrid g = region;
  Kokkos::parallel_for(
      "dpm::statistics::frame", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        const bool in = g.coord(x(i, 0), 0) >= 0 && g.coord(x(i, 1), 1) >= 0;
        const double m = in ? mass(i) : 0.0;
        vals(i, 0) = m;
        vals(i, 1) = sp(i) == species ? m : 0.0;
      });
}

// The same per cell of the grid (kind = "frame" with `cells`): the
// particles binned by the cell of their centre (cl), and per cell the mass
// of all its particles and of the species' into the two columns of `cell`
// (cells x 2), summed in the binning's order: the same bits on any thread
// count and backend.
template <class Space, int D, class Layout>
void frame_cell_masses(const ParticleViews<Space, D, Layout>& p, const StatisticsGrid& grid, int species,
                       CellList<Space>& cl, const Kokkos::View<double**, typename Space::memory_space>& cell) {
  bin_particles<Space, D>(p.x, p.size(), grid, cl);
  auto start = cl.cell_start;
  auto sorted = cl.sorted;
  auto mass = p.mass;
  auto sp = p.species;
  Kokkos::parallel_for(
      "dpm::statistics::frame_cells", Kokkos::RangePolicy<Space>(0, grid.nx * grid.ny), KOKKOS_LAMBDA(const int c) {
        double all = 0.0, of = 0.0;
        for (int k = start(c); k < start(c + 1); ++k) {
          const int i = sorted(k);
          all += mass(i);
          of += sp(i) == species ? mass(i) : 0.0;
        }
        cell(c, 0) = all;
        cell(c, 1) = of;
      });
}

}  // namespace dpm
