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

#include "vec.hpp"

namespace dpm {

// Parameters of one pair kind (species-species or species-wall). Damping is
// stored as a factor c with eta = c * sqrt(m_eff), m_eff = 1/B2, so that each
// contact of a polydisperse bed gets exactly its restitution.
struct SoftSphereParams {
  double normal_stiffness = 0.0;       // k_n, N/m
  double tangential_stiffness = 0.0;   // k_t, N/m
  double normal_damping_factor = 0.0;  // c_n, sqrt(N/m)
  double tangential_damping_factor = 0.0;  // c_t, sqrt(N/m)
  double friction = 0.0;               // mu
};

// eq 2.56 with eq 2.55 inserted: eta_n = -2 ln e sqrt(k_n / B2) / sqrt(pi^2 + ln^2 e);
// e = 0 gives the critical form eq 2.57, eta_n = 2 sqrt(k_n / B2).
inline double normal_damping_factor(double restitution, double normal_stiffness) {
  if (restitution <= 0.0) return 2.0 * std::sqrt(normal_stiffness);
  const double l = std::log(restitution);
  return -2.0 * l * std::sqrt(normal_stiffness) / std::sqrt(M_PI * M_PI + l * l);
}

// eq 2.60 with eq 2.58 and B1 = 7/2 B2 (eq 2.15-2.16, solid spheres):
// eta_t = -2 ln b0 sqrt(k_t / B1) / sqrt(pi^2 + ln^2 b0); b0 = 0 gives the
// critically damped form eta_t = 2 sqrt(k_t / B1). (The OCR of eq 2.61 reads
// "4/7"; the form used here is the b0 -> 0 limit of eq 2.60, i.e. critical
// damping of the tangential oscillator of eq 2.58.)
inline double tangential_damping_factor(double tangential_restitution, double tangential_stiffness) {
  const double inv_sqrt_b1_ratio = std::sqrt(2.0 / 7.0);
  if (tangential_restitution <= 0.0) return 2.0 * inv_sqrt_b1_ratio * std::sqrt(tangential_stiffness);
  const double l = std::log(tangential_restitution);
  return -2.0 * l * inv_sqrt_b1_ratio * std::sqrt(tangential_stiffness) / std::sqrt(M_PI * M_PI + l * l);
}

inline SoftSphereParams make_soft_sphere_params(double restitution, double friction,
                                                double tangential_restitution, double normal_stiffness,
                                                double tangential_stiffness) {
  SoftSphereParams p;
  p.normal_stiffness = normal_stiffness;
  p.tangential_stiffness = tangential_stiffness;
  p.normal_damping_factor = normal_damping_factor(restitution, normal_stiffness);
  p.tangential_damping_factor = tangential_damping_factor(tangential_restitution, tangential_stiffness);
  p.friction = friction;
  return p;
}

// Normal contact time, eq 2.55: t = sqrt((pi^2 + ln^2 e) / (B2 k_n)); for
// e = 0 (infinite contact time) the undamped half period pi / sqrt(B2 k_n)
// is returned, the time scale that limits the explicit integration.
inline double normal_contact_time(double restitution, double b2, double normal_stiffness) {
  const double l = restitution > 0.0 ? std::log(restitution) : 0.0;
  return std::sqrt((M_PI * M_PI + l * l) / (b2 * normal_stiffness));
}
// Tangential contact time, eq 2.58 with B1 = 7/2 B2.
inline double tangential_contact_time(double tangential_restitution, double b2, double tangential_stiffness) {
  const double l = tangential_restitution > 0.0 ? std::log(tangential_restitution) : 0.0;
  return std::sqrt((M_PI * M_PI + l * l) / (3.5 * b2 * tangential_stiffness));
}

template <int D>
struct ContactForce {
  Vec<D> force;    // on a
  Spin<D> torque;  // on a: R_a n x F_t (eq 2.53)
  bool sliding;
};

// One contact evaluation. `xi` is the tangential displacement (eq 2.46),
// updated in place: projected onto the current tangent plane (the spring
// turns with the contact), advanced by v_t dt, and cut back to the slider
// limit when sliding. `sqrt_meff` is sqrt(1/B2) of the pair (eq 2.16), which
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
    // eq 2.50: |F_t| = mu |F_n|, along the trial force (which points against
    // the slip); the spring is cut back to carry exactly the slider force.
    sliding = true;
    f_t = (limit / sqrt_(ft_mag2)) * f_t;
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
KOKKOS_INLINE_FUNCTION ContactForce<D> soft_sphere_contact(const SoftSphereParams& p, const Vec<D>& n,
                                                           double overlap, const Vec<D>& v_ab,
                                                           double m_eff, double radius_a, double dt,
                                                           Vec<D>& xi) {
  return soft_sphere_contact_sqrtm<D>(p, n, overlap, v_ab, sqrt_(m_eff), radius_a, dt, xi);
}

// Elastic energy stored in a contact (both springs).
template <int D>
KOKKOS_INLINE_FUNCTION double soft_sphere_elastic_energy(const SoftSphereParams& p, double overlap,
                                                         const Vec<D>& xi) {
  return 0.5 * p.normal_stiffness * overlap * overlap + 0.5 * p.tangential_stiffness * dot(xi, xi);
}

}  // namespace dpm
