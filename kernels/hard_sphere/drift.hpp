#pragma once
// The end of a hard-sphere step: every particle moved to t = DT from its
// record (lazy update, thesis ch. 2 §2.4), with the largest displacement
// since the list build and a finiteness check. Label family: dpm::hard_sphere.
#include <Kokkos_Core.hpp>

#include <cmath>

#include "kernels/hard_sphere/records.hpp"

namespace dpm {
struct StepEnd {
  double max_displacement = 0;  // largest |x - x_build| on any axis since the list build
  bool finite = true;
};

// Moves every particle to the end of the step (t = horizon): the state x, v
// from the records.
template <class Space, int D, class XV, class VV, class XB>
StepEnd drift_to_end(const HardSphereRecords<Space, D>& records, const XV& x, const VV& v, const XB& x_build,
                     double horizon) {
  auto rec = records.rec;
  const long n = static_cast<long>(rec.extent(0));
  double dmax = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::drift", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, double& m) {
        const HardSphereRecord<D>& r = rec(i);
        const double dt = horizon - r.t_ref;
        double d = 0.0;
        for (int k = 0; k < D; ++k) {
          const double xk = dt != 0.0 ? r.x[k] + r.v[k] * dt : r.x[k];
          x(i, k) = xk;
          v(i, k) = r.v[k];
          const double dk = xk - x_build(i, k);
          const double ad = dk < 0 ? -dk : dk;
          if (!(ad <= d)) d = ad;                             // NaN propagates
          if (!(r.v[k] - r.v[k] == 0.0)) d = HUGE_VAL * 0.0;  // NaN or inf velocity: NaN
        }
        if (!(d <= m)) m = d;
      },
      Kokkos::Max<double>(dmax));
  StepEnd s;
  s.finite = dmax == dmax && dmax < HUGE_VAL;
  s.max_displacement = s.finite ? dmax : 0.0;
  return s;
}

}  // namespace dpm
