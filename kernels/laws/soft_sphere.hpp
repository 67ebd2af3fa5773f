#pragma once
// Linear spring/dash-pot contact law with a Coulomb slider (thesis ch. 2 §3,
// eqs 2.39-2.61). Pure functions, no Views, no loops.
//
// Convention (written down once for the whole code): for a contact of
// particle a with partner b, the unit normal n points from a to b (eq 2.40)
// and the relative velocity of a's surface with respect to b's at the contact
// point is v_ab = (v_a - v_b) + (R_a w_a + R_b w_b) x n (eq 2.41). The law
// returns the force ON a; b receives the opposite force. A wall is a partner
// of infinite mass with R_b w_b = 0 and n pointing from a into the wall. The
// hard-sphere model (thesis eq 2.1) uses the opposite normal; it converts at
// its own boundary so that both models share one physical outcome.
//
// Evaluated from b's side with n_ba = -n_ab and history xi_ba = -xi_ab, every
// operation here negates exactly in IEEE arithmetic, so a full neighbour list
// gives F_ba == -F_ab bit for bit (Newton's third law without atomics).
#include <cmath>

#include "kernels/laws/soft_sphere_params.hpp"
#include "kernels/laws/vec.hpp"

namespace dpm {

template <int D>
struct ContactForce {
  Vec<D> force;    // on a
  Spin<D> torque;  // on a: R_a n x F_t (eq 2.53)
  bool sliding;
};

// One contact evaluation. `xi` is the tangential displacement (eq 2.46),
// updated in place: projected onto the current tangent plane (the spring
// turns with the contact), advanced by v_t dt, and cut back to the slider
// force when sliding. `sqrt_meff` is sqrt(1/B2) of the pair (eq 2.16), which
// the damping coefficients scale with (eqs 2.56, 2.60).
template <int D>
KOKKOS_FORCEINLINE_FUNCTION ContactForce<D> soft_sphere_contact_sqrtm(const SoftSphereParams& p, const Vec<D>& n,
                                                                      double overlap, const Vec<D>& v_ab,
                                                                      double sqrt_meff, double radius_a, double dt,
                                                                      Vec<D>& xi) {
  const double vn = dot(v_ab, n);
  const Vec<D> v_t = v_ab - vn * n;  // eqs 2.42-2.43
  xi = xi - dot(xi, n) * n;
  xi = xi + dt * v_t;  // eq 2.46
  const double eta_n = p.normal_damping_factor * sqrt_meff;
  const double eta_t = p.tangential_damping_factor * sqrt_meff;
  // eq 2.47: F_n = -k_n x_n n - eta_n v_n = fn_s n
  const double fn_s = -(p.normal_stiffness * overlap + eta_n * vn);
  Vec<D> f_t = (-p.tangential_stiffness) * xi - eta_t * v_t;  // eq 2.48
  const double ft_mag2 = dot(f_t, f_t);
  const double limit = p.friction * (fn_s < 0.0 ? -fn_s : fn_s);
  bool sliding = false;
  if (ft_mag2 > limit * limit) {  // eq 2.49
    // eq 2.50: F_t = -mu |F_n| t, t = v_t / |v_t| (eq 2.44): against the
    // slip of this instant, also when the spring still holds the load of a
    // slip the other way (the trial force then points along the slip).
    // Without any slip (a loaded spring whose normal load dropped) t is
    // undefined and the slider holds against the spring: along the trial
    // force. The spring is cut back to carry exactly the slider force.
    sliding = true;
    const double vt2 = dot(v_t, v_t);
    f_t = vt2 > 0.0 ? (-limit / sqrt_(vt2)) * v_t : (limit / sqrt_(ft_mag2)) * f_t;
    xi = p.tangential_stiffness > 0.0 ? (-1.0 / p.tangential_stiffness) * f_t : Vec<D>::zero();
  }
  ContactForce<D> r;
  r.force = fn_s * n + f_t;
  r.torque = radius_a * torque_of(n, f_t);
  r.sliding = sliding;
  return r;
}

// The same with the pair's effective mass m_eff = 1/B2.
template <int D>
KOKKOS_INLINE_FUNCTION ContactForce<D> soft_sphere_contact(const SoftSphereParams& p, const Vec<D>& n, double overlap,
                                                           const Vec<D>& v_ab, double m_eff, double radius_a, double dt,
                                                           Vec<D>& xi) {
  return soft_sphere_contact_sqrtm<D>(p, n, overlap, v_ab, sqrt_(m_eff), radius_a, dt, xi);
}

// Elastic energy stored in a contact (both springs).
template <int D>
KOKKOS_INLINE_FUNCTION double soft_sphere_elastic_energy(const SoftSphereParams& p, double overlap, const Vec<D>& xi) {
  return 0.5 * p.normal_stiffness * overlap * overlap + 0.5 * p.tangential_stiffness * dot(xi, xi);
}

}  // namespace dpm
