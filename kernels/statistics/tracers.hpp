#pragma once
// The state of the tracer particles (the scene's [tracers], docs/scenes.md):
// the positions and velocities of a few chosen particles, found by id, as a
// positron emission particle tracking camera records its tracer (thesis ch.
// 8 §3). Each tracer's row is written by the one particle that carries its
// id: the same bits on any thread count and backend. Label family:
// dpm::statistics.
#include <Kokkos_Core.hpp>

#include <cmath>
#include <vector>

#include "kernels/common/particle_views.hpp"
#include "kernels/statistics/tracking.hpp"

namespace dpm {

template <class Space, int D>
class TracerGather {
  using mem = typename Space::memory_space;

 public:
  // `ids` ascending, as core/scene/tracer_spec.hpp holds them
  explicit TracerGather(const std::vector<long>& ids)
      : ids_(device_ids<Space>(ids, "dpm::statistics::tracer_ids")),
        rows_("dpm::statistics::tracer_rows", ids.size(), 2 * D) {}

  // Row k: the position (D) then the velocity (D) of the particle with the
  // k-th id, NaN when no particle carries it.
  template <class Layout>
  std::vector<double> operator()(const ParticleViews<Space, D, Layout>& p) const {
    auto ids = ids_;
    auto rows = rows_;
    auto x = p.x;
    auto v = p.v;
    auto id = p.id;
    const long n = static_cast<long>(ids.extent(0));
    Kokkos::deep_copy(rows, std::nan(""));
    Kokkos::parallel_for(
        "dpm::statistics::tracers", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
          const long k = id_position(ids, n, id(i));
          if (k < 0) return;
          for (int d = 0; d < D; ++d) {
            rows(k, d) = x(i, d);
            rows(k, D + d) = v(i, d);
          }
        });
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), rows);
    return std::vector<double>(h.data(), h.data() + h.size());
  }

 private:
  Kokkos::View<long*, mem> ids_;
  Kokkos::View<double**, Kokkos::LayoutRight, mem> rows_;
};

}  // namespace dpm
