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

}  // namespace dpm
