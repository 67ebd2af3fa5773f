#pragma once
// One sample of the Eulerian statistics (core/scene/statistics_spec.hpp,
// docs/output.md): the particles binned by the cell of their centre on an
// nx x ny grid over a region of the x-y plane (all depths together in 3-D),
// and per cell the sums of
//   q = 0      particles
//   q = 1      solids measure: pi R^2 (2-D, an area) or 4/3 pi R^3 (3-D)
//   q = 2      mass
//   q = 3-5    m v_x, m v_y, m v_z (0 in 2-D)
//   q = 6      m |v|^2
//   per species s, from q = 7 + 3 s: measure, m v_x, m v_y
// Each particle's terms are added to the running sums over the samples, in
// the order sample, then particle index within its cell (the binning's
// order): the same bits on any thread count and backend. Label family: dpm::statistics.
#include <Kokkos_Core.hpp>
#include <cmath>

#include "kernels/common/binning.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/laws/vec.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {

// The grid of a statistic as bin_particles sees it: cells (i, j) of the
// region, index j nx + i; a particle outside the region goes to the extra
// cell nx ny, which is not summed.
struct StatisticsGrid {
  double x0 = 0, y0 = 0, x1 = 1, y1 = 1, inv_dx = 1, inv_dy = 1;
  int nx = 1, ny = 1;
  KOKKOS_INLINE_FUNCTION int cells() const { return nx * ny + 1; }
  // the column (axis 0) or row (axis 1) of a coordinate, -1 outside
  KOKKOS_INLINE_FUNCTION int coord(double v, int axis) const {
    if (axis == 2) return 0;
    const double lo = axis == 0 ? x0 : y0, hi = axis == 0 ? x1 : y1, inv = axis == 0 ? inv_dx : inv_dy;
    const int n = axis == 0 ? nx : ny;
    if (!(v >= lo && v < hi)) return v == hi ? n - 1 : -1;  // (the upper edge belongs to the last cell)
    const int k = static_cast<int>((v - lo) * inv);
    return k < n ? k : n - 1;
  }
  KOKKOS_INLINE_FUNCTION int index(int i, int j, int) const { return i < 0 || j < 0 ? nx * ny : j * nx + i; }
};

// The quantities per cell of one statistic with S species.
KOKKOS_INLINE_FUNCTION int eulerian_quantities(int species) { return 7 + 3 * species; }

// Bins the particles into the grid (cl) and adds one sample's sums to
// `sums` (cells nx ny x eulerian_quantities(S)).
template <class Space, int D, class Layout>
void eulerian_sample(const ParticleViews<Space, D, Layout>& p, const StatisticsGrid& grid, int species,
                     CellList<Space>& cl,
                     const Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space>& sums) {
  const long n = p.size();
  bin_particles<Space, D>(p.x, n, grid, cl);
  auto start = cl.cell_start;
  auto sorted = cl.sorted;
  auto v = p.v;
  auto rad = p.radius;
  auto mass = p.mass;
  auto sp = p.species;
  const int cells = grid.nx * grid.ny;
  const int Q = eulerian_quantities(species);
  Kokkos::parallel_for(
      "dpm::statistics::eulerian", Kokkos::RangePolicy<Space>(0, cells), KOKKOS_LAMBDA(const int c) {
        for (int k = start(c); k < start(c + 1); ++k) {
          const int i = sorted(k);
          const double r = rad(i), mi = mass(i);
          const double a = D == 3 ? 4.0 / 3.0 * kPi * r * r * r : kPi * r * r;
          double v2 = 0.0;
          for (int d = 0; d < D; ++d) v2 += v(i, d) * v(i, d);
          const double mx = mi * v(i, 0), my = mi * v(i, 1), mz = D == 3 ? mi * v(i, D - 1) : 0.0, me = mi * v2;
          sums(c, 0) += 1.0;
          sums(c, 1) += a;
          sums(c, 2) += mi;
          sums(c, 3) += mx;
          sums(c, 4) += my;
          sums(c, 5) += mz;
          sums(c, 6) += me;
          const int q = 7 + 3 * sp(i);
          if (q + 2 < Q) {
            sums(c, q) += a;
            sums(c, q + 1) += mx;
            sums(c, q + 2) += my;
          }
        }
      });
}

}  // namespace dpm
