#pragma once
// The degree of segregation of a binary mixture (Goldschmidt, Link,
// Mellema and Kuipers, Powder Technol. 138 (2003) 135-159), the index of
// a [[statistics]] entry of kind = "segregation" and its series column
// (docs/scenes.md, "[[statistics]]"):
//   S     = h_f / h_j            the flotsam's mean height over the jetsam's
//   S_max = (1 + f_j) / f_j      S of the completely segregated bed: the
//                                jetsam in a bottom layer of the share f_j of
//                                the solids, the flotsam in a layer above it
//   s     = (S - 1) / (S_max - 1)
// h are mass-weighted mean heights above the region's floor, f_j the
// jetsam's share of the two species' solids (2-D: area, the plane's
// packing; 3-D: volume). s = 0 for a perfect mix, 1 for complete
// segregation, -f_j / (2 - f_j) for the reverse order. Thesis ch. 6 reports
// the jetsam's mass fraction over slices instead (Figs 6.3, 6.5); this
// single number follows the same segregation over time.
// Label family: dpm::statistics.
#include <Kokkos_Core.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "kernels/common/particle_views.hpp"
#include "kernels/laws/void_fraction.hpp"
#include "kernels/statistics/eulerian.hpp"

namespace dpm {

// Columns of `vals` (N x 6) per particle in the region: mass, mass x height
// and solids measure of the jetsam (0-2) and of the flotsam (3-5).
constexpr int kSegregationColumns = 6;

template <class Space, int D, class Layout>
void segregation_moments(const ParticleViews<Space, D, Layout>& p, const StatisticsGrid& region, int jetsam,
                         int flotsam, const Kokkos::View<double**, typename Space::memory_space>& vals) {
  auto x = p.x;
  auto mass = p.mass;
  auto radius = p.radius;
  auto sp = p.species;
  const StatisticsGrid g = region;
  Kokkos::parallel_for(
      "dpm::statistics::segregation", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        const bool in = g.coord(x(i, 0), 0) >= 0 && g.coord(x(i, 1), 1) >= 0;
        const double r = radius(i);
        const double measure = D == 3 ? 4.0 / 3.0 * kPi * r * r * r : kPi * r * r;
        const double m = mass(i), h = x(i, 1) - g.y0;
        const bool j = in && sp(i) == jetsam, f = in && sp(i) == flotsam;
        vals(i, 0) = j ? m : 0.0;
        vals(i, 1) = j ? m * h : 0.0;
        vals(i, 2) = j ? measure : 0.0;
        vals(i, 3) = f ? m : 0.0;
        vals(i, 4) = f ? m * h : 0.0;
        vals(i, 5) = f ? measure : 0.0;
      });
}

// The mean heights and s from the column sums of segregation_moments; s is
// NaN when either species has no particle in the region or the jetsam's
// mean height is 0.
struct SegregationDegree {
  double jetsam_height = std::numeric_limits<double>::quiet_NaN();
  double flotsam_height = std::numeric_limits<double>::quiet_NaN();
  double s = std::numeric_limits<double>::quiet_NaN();
  bool defined() const { return s == s; }
};

inline SegregationDegree segregation_degree(const std::vector<double>& sums) {
  SegregationDegree d;
  const double mj = sums[0], mf = sums[3], vj = sums[2], vf = sums[5];
  if (!(mj > 0.0 && mf > 0.0)) return d;
  d.jetsam_height = sums[1] / mj;
  d.flotsam_height = sums[4] / mf;
  if (!(d.jetsam_height > 0.0)) return d;
  const double fj = vj / (vj + vf);
  const double S = d.flotsam_height / d.jetsam_height, S_max = (1.0 + fj) / fj;
  d.s = (S - 1.0) / (S_max - 1.0);
  return d;
}

}  // namespace dpm
