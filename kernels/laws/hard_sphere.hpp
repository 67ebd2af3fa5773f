#pragma once
// Hard-sphere collision law and collision-time prediction (thesis ch. 2 §2,
// eqs 2.1-2.32). Pure functions: no Views, no loops, no allocation.
//
// Sign convention
// ---------------
// One convention for both contact models (the same as soft_sphere.hpp): for
// a pair (a, b) the unit normal n points from a to b, n = (r_b - r_a) / |r_b - r_a|,
// and the velocity of a's surface relative to b's at the contact point is
//     v_ab = (v_a - v_b) + (R_a w_a + R_b w_b) x n                   (eq 2.41)
// The thesis' hard-sphere section uses the opposite normal n_th = -n (eq 2.1,
// from b to a); its eq 2.12, v_ab = (v_a - v_b) - (R_a w_a + R_b w_b) x n_th,
// is the same vector: the sign of the rotation term flips with the normal,
// the contact-point velocity does not. In this notation
//   - u_n = v_ab . n = -(v_ab . n_th) is positive for an approaching pair;
//   - the tangential part v_t = v_ab - u_n n is the same in both notations;
//   - J is the impulse on a (eq 2.2), b receives -J (eq 2.3); with the
//     thesis' J_n = (1 + e) u_n / B2 >= 0 (eq 2.20), J = -J_n n + J_t;
//   - the angular impulse on a is (R_a n) x J and on b (-R_b n) x (-J) =
//     R_b n x J (eqs 2.4-2.5 with n_th = -n), so both spins change by
//     R n x J / I, as in eq 2.7.
// A wall is a partner with 1/m = 0, 1/I = 0 and radius 0 (at rest, as in all
// simulations of the thesis), and n points from the particle into the wall,
// as for the soft-sphere wall contact (kernels/soft_sphere/contact_forces.hpp, wall_normal).
//
// B1 and B2 for unequal bodies (eqs 2.14-2.16)
// --------------------------------------------
// Inserting eqs 2.2-2.5 into eq 2.12 gives
//     v_ab - v_ab,0 = B2 J + (R_a^2/I_a + R_b^2/I_b) (J - n (J.n))
// i.e. eq 2.14 with B2 = 1/m_a + 1/m_b (eq 2.16) and, in general,
//     B1 = B2 + R_a^2/I_a + R_b^2/I_b.
// For solid spheres, I = 2/5 m R^2 (eq 2.8), R^2/I = 5/(2m) whatever the
// radius, so B1 = 7/2 B2 (eq 2.15) holds for unequal radii and for walls.
// In 2-D the thesis keeps spheres (§2: "perfect, homogeneous spheres"; only
// the z-components vanish and only rotation about z is considered), and so
// does the soft-sphere integrator (kernels/common/integrate.hpp, inverse_inertia):
// solid_sphere() below uses the same I in 2-D and 3-D.
//
// Signs and readings of the thesis text
// -------------------------------------
// - eqs 2.18 and 2.29 as printed carry the sign of Foerster et al. (1994),
//   where n.J <= 0; with eq 2.20 (J_n >= 0), as used by eqs 2.21-2.24, they
//   read |J_t| = mu J_n and, for a sliding collision,
//       E_t = mu J_n (|v_t0| - mu B1 J_n / 2) >= 0                (eq 2.29).
//   Both follow from the energy lost by the impulse,
//   E = -J.v_ab,0 - B2 J_n^2/2 - B1 |J_t|^2/2, which splits into eq 2.27 and
//   eq 2.28/2.29; the tests check the sum against the kinetic energies.
// - eqs 2.64-2.65 as printed have Psi_before and Psi_after exchanged; the
//   model gives Psi_after = -beta0 Psi_before (sticking) and Psi_after =
//   Psi_before - (B1/B2)(1 + e) mu (sliding), B1/B2 = 7/2; the tests check it.
// - eq 2.32 as printed, ((|x_wall| + R_a) - |r_x,a|) / v_x,a, is read as
//   (distance from the centre to the wall - R_a) / approach speed.
//
// MINCO
// -----
// A collision with u_n below `elastic_below` is perfectly elastic in the
// normal direction, e = 1 (text after eq 2.19). The thesis changes only e:
// friction and tangential restitution still apply, with J_n from e = 1.
#include <math.h>

#include "kernels/laws/hard_sphere_params.hpp"
#include "kernels/laws/vec.hpp"

namespace dpm {

// What a collision needs of a body: inverse mass, inverse moment of inertia
// and the distance from its centre to the contact point.
struct HardSphereBody {
  double inv_mass;
  double inv_inertia;
  double radius;
};

// A solid sphere, I = 2/5 m R^2 (eq 2.8), in 2-D and 3-D. The inverse inertia
// is the same expression as inverse_inertia() in kernels/common/integrate.hpp.
KOKKOS_INLINE_FUNCTION HardSphereBody solid_sphere(double mass, double radius) {
  HardSphereBody b;
  b.inv_mass = 1.0 / mass;
  b.inv_inertia = 1.0 / (0.4 * mass * radius * radius);
  b.radius = radius;
  return b;
}

// The wall: infinitely massive, at rest (1/m_b = 0 in eqs 2.15-2.16).
KOKKOS_INLINE_FUNCTION HardSphereBody immovable_wall() {
  HardSphereBody b;
  b.inv_mass = 0.0;
  b.inv_inertia = 0.0;
  b.radius = 0.0;
  return b;
}

template <int D>
struct HardSphereImpulse {
  Vec<D> impulse;                // J on a; b receives -J
  bool sliding;                  // eq 2.21 (true) or eq 2.22, sticking (false)
  bool elastic;                  // u_n < elastic_below: e = 1 was used (MINCO)
  double dissipated_normal;      // eq 2.27, J
  double dissipated_tangential;  // eq 2.28 (sticking) or eq 2.29 (sliding), J
};

// Unit normal from a to b.
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> pair_normal(const Vec<D>& x_a, const Vec<D>& x_b) {
  const Vec<D> d = x_b - x_a;
  return (1.0 / sqrt_(dot(d, d))) * d;
}

// The collision impulse (eqs 2.17-2.29) from the contact-point relative
// velocity v_ab,0 (eq 2.41) and the pair's B1, B2. A pair that does not
// approach (u_n <= 0) gets no impulse and dissipates nothing.
template <int D>
KOKKOS_INLINE_FUNCTION HardSphereImpulse<D> hard_sphere_impulse(const HardSphereParams& p, const Vec<D>& n,
                                                                const Vec<D>& v_ab, double b1, double b2) {
  HardSphereImpulse<D> r;
  r.impulse = Vec<D>::zero();
  r.sliding = false;
  r.elastic = false;
  r.dissipated_normal = 0.0;
  r.dissipated_tangential = 0.0;
  const double un = dot(v_ab, n);
  if (!(un > 0.0)) return r;
  r.elastic = un < p.elastic_below;
  const double e = r.elastic ? 1.0 : p.restitution;
  const double beta0 = p.tangential_restitution;
  const double jn = (1.0 + e) * un / b2;  // eq 2.20
  const Vec<D> vt = v_ab - un * n;        // |vt| = v_ab,0 . t, eq 2.13
  const double vt2 = dot(vt, vt);
  const double vt_mag = sqrt_(vt2);
  // eqs 2.21-2.22 without the division: sliding when the friction impulse
  // mu J_n is smaller than the sticking one (1 + beta0) |v_t| / B1.
  r.sliding = p.friction * jn * b1 < (1.0 + beta0) * vt_mag;
  Vec<D> jt;
  if (r.sliding) {                          // here vt_mag > 0
    const double jt_mag = p.friction * jn;  // eq 2.24
    jt = (-jt_mag / vt_mag) * vt;
    r.dissipated_tangential = jt_mag * (vt_mag - 0.5 * b1 * jt_mag);  // eq 2.29
  } else {
    jt = (-(1.0 + beta0) / b1) * vt;                                             // eq 2.23: v_t' = -beta0 v_t
    r.dissipated_tangential = (1.0 - beta0) * (1.0 + beta0) * vt2 / (2.0 * b1);  // eq 2.28
  }
  r.impulse = jt - jn * n;                                             // eq 2.25
  r.dissipated_normal = (1.0 - e) * (1.0 + e) * un * un / (2.0 * b2);  // eq 2.27
  return r;
}

// Collision of a and b at contact with normal n (from a to b): updates the
// velocities and spins in place (eqs 2.6-2.7) and returns the impulse on a.
template <int D>
KOKKOS_INLINE_FUNCTION HardSphereImpulse<D> hard_sphere_collide(const HardSphereParams& p, const Vec<D>& n,
                                                                const HardSphereBody& a, Vec<D>& v_a, Spin<D>& w_a,
                                                                const HardSphereBody& b, Vec<D>& v_b, Spin<D>& w_b) {
  const Vec<D> v_ab = (v_a - v_b) + cross(a.radius * w_a + b.radius * w_b, n);  // eq 2.12 = eq 2.41
  const double b2 = a.inv_mass + b.inv_mass;                                    // eq 2.16
  const double b1 = b2 + a.radius * a.radius * a.inv_inertia + b.radius * b.radius * b.inv_inertia;  // eq 2.15
  const HardSphereImpulse<D> r = hard_sphere_impulse<D>(p, n, v_ab, b1, b2);
  const Spin<D> arm = torque_of(n, r.impulse);  // n x J
  v_a = v_a + a.inv_mass * r.impulse;
  v_b = v_b - b.inv_mass * r.impulse;
  w_a = w_a + (a.radius * a.inv_inertia) * arm;
  w_b = w_b + (b.radius * b.inv_inertia) * arm;
  return r;
}

// Collision of a with a flat wall at rest; n points from a into the wall.
template <int D>
KOKKOS_INLINE_FUNCTION HardSphereImpulse<D> hard_sphere_collide_wall(const HardSphereParams& p, const Vec<D>& n,
                                                                     const HardSphereBody& a, Vec<D>& v_a,
                                                                     Spin<D>& w_a) {
  Vec<D> v_wall = Vec<D>::zero();
  Spin<D> w_wall = Spin<D>::zero();
  return hard_sphere_collide<D>(p, n, a, v_a, w_a, immovable_wall(), v_wall, w_wall);
}

}  // namespace dpm
