#pragma once
// The equations of motion of one particle (thesis ch. 2, eqs 2.34-2.38):
// the inverse moment of inertia of a solid sphere, the power of a force and
// torque, and a kick of the velocities. Pure functions, used by the
// integrators (kernels/common/integrate.hpp, kernels/soft_sphere/).
#include <Kokkos_Macros.hpp>

#include "kernels/laws/vec.hpp"

namespace dpm {
// 1 / I with I = 2/5 m R^2 (eq 2.8)
KOKKOS_FORCEINLINE_FUNCTION double inverse_inertia(double m, double r) { return 1.0 / (0.4 * m * r * r); }

// Power F.v + T.w of a force and torque at the given velocities.
template <int D>
KOKKOS_FORCEINLINE_FUNCTION double power(const Vec<D>& F, const Spin<D>& T, const Vec<D>& v, const Spin<D>& w) {
  double pw = 0.0;
  for (int k = 0; k < D; ++k) pw += F[k] * v[k];
  for (int k = 0; k < SpinDim<D>::value; ++k) pw += T[k] * w[k];
  return pw;
}

// Kick: v += (F/m - g e_y) h, w += (T/I) h. Returns F.u + T.u_w, where u is
// the velocity after the kick or, with `midpoint`, the mean of the
// velocities before and after it. `g` is a uniform external acceleration
// along -y (gravity); it does no booked work (its work is the change of
// potential energy).
template <int D>
KOKKOS_FORCEINLINE_FUNCTION double kick_one(const Vec<D>& F, const Spin<D>& T, double inv_m, double inv_i, double g,
                                            double h, bool midpoint, Vec<D>& v, Spin<D>& w) {
  double pw = 0.0;
  for (int k = 0; k < D; ++k) {
    const double v0 = v[k];
    const double vk = v0 + (F[k] * inv_m - (k == 1 ? g : 0.0)) * h;
    v[k] = vk;
    pw += F[k] * (midpoint ? 0.5 * (v0 + vk) : vk);
  }
  for (int k = 0; k < SpinDim<D>::value; ++k) {
    const double w0 = w[k];
    const double wk = w0 + T[k] * inv_i * h;
    w[k] = wk;
    pw += T[k] * (midpoint ? 0.5 * (w0 + wk) : wk);
  }
  return pw;
}

}  // namespace dpm
