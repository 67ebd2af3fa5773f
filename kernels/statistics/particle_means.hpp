#pragma once
// One sample of a per-particle statistic (core/scene/statistics_spec.hpp,
// kind = "particle"; thesis ch. 8 §4): each particle adds its velocity, its
// speed and its position to its own running sums, row i of `sums`
// (N x (2 D + 1): v, |v|, x). No particle touches another's row: the same
// bits on any thread count. Label family: dpm::statistics.
#include <Kokkos_Core.hpp>

#include "kernels/common/particle_views.hpp"
#include "kernels/laws/vec.hpp"

namespace dpm {

template <class Space, int D, class Layout>
void particle_sums(const ParticleViews<Space, D, Layout>& p,
                   const Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space>& sums) {
  auto x = p.x;
  auto v = p.v;
  Kokkos::parallel_for(
      "dpm::statistics::particle", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        double v2 = 0.0;
        for (int d = 0; d < D; ++d) {
          sums(i, d) += v(i, d);
          v2 += v(i, d) * v(i, d);
          sums(i, D + 1 + d) += x(i, d);
        }
        sums(i, D) += sqrt_(v2);
      });
}

}  // namespace dpm
