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
// as for the soft-sphere wall contact (kernels/contact_sweep.hpp, wall_normal).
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
// does the soft-sphere integrator (kernels/integrate.hpp, inverse_inertia):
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

#include "hard_sphere_params.hpp"
#include "vec.hpp"

namespace dpm {

// What a collision needs of a body: inverse mass, inverse moment of inertia
// and the distance from its centre to the contact point.
struct HardSphereBody {
  double inv_mass;
  double inv_inertia;
  double radius;
};

// A solid sphere, I = 2/5 m R^2 (eq 2.8), in 2-D and 3-D. The inverse inertia
// is the same expression as inverse_inertia() in kernels/integrate.hpp.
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

// ---------------------------------------------------------------------------
// Collision-time prediction (eqs 2.31-2.32). Free flight at constant
// velocity: gravity and drag act as kicks at the start of a time step.

// "No event": +infinity, so that the earliest event is a plain minimum.
KOKKOS_INLINE_FUNCTION double no_event() { return HUGE_VAL; }

// Relative approach speed below which a pair counts as moving tangentially:
// |r.v| <= kTangentialTolerance |r| |v| is round-off of a tangential motion
// (a touching pair that slides or rolls on). It only decides for pairs that
// touch to round-off: any pair with a real gap misses at such an angle.
constexpr double kTangentialTolerance = 1.0e-12;

// Time from now until |r + v s| = sigma, for relative position r = x_a - x_b
// and relative velocity v = v_a - v_b (eq 2.31, rotation not included):
//  - receding or tangential (r.v >= 0, or within kTangentialTolerance):
//    no_event(), also when the pair overlaps;
//  - approaching and touching or overlapping: 0 (collide now);
//  - otherwise the smaller root of |v|^2 s^2 + 2 (r.v) s + r^2 - sigma^2 = 0,
//    written as c / (-b + sqrt(disc)) (no cancellation, since b < 0), with
//    disc = |v|^2 sigma^2 - |r x v|^2, which equals (r.v)^2 - |v|^2 (r^2 -
//    sigma^2) without its cancellation; disc < 0: the pair misses.
// The result is never negative.
template <int D>
KOKKOS_INLINE_FUNCTION double time_to_contact(const Vec<D>& r, const Vec<D>& v, double sigma) {
  const double b = dot(r, v);
  if (!(b < 0.0)) return no_event();
  const double a = dot(v, v);
  const double rr = dot(r, r);
  if (b * b <= (kTangentialTolerance * kTangentialTolerance) * (a * rr)) return no_event();
  const double c = rr - sigma * sigma;
  if (c <= 0.0) return 0.0;
  const Spin<D> rxv = torque_of(r, v);
  const double disc = a * (sigma * sigma) - dot(rxv, rxv);
  if (disc < 0.0) return no_event();
  return c / (sqrt_(disc) - b);
}

// Absolute time of the next collision of particles a and b, each given by
// its position x at its own reference time t and its velocity; r_sum =
// R_a + R_b. Evaluated from t0 = max(t_a, t_b) with the operands in the
// order of their ids, so that predict_pair(a, b) and predict_pair(b, a) are
// bitwise equal and depend only on the two stored states. (The formulas are
// symmetric under the exchange already: r and v only change sign, and every
// product pairs two of them; the fixed order keeps this true whatever a
// compiler reassociates.) Returns a time >= t0, or no_event().
template <int D>
KOKKOS_INLINE_FUNCTION double predict_pair(int id_a, const Vec<D>& x_a, const Vec<D>& v_a, double t_a, int id_b,
                                           const Vec<D>& x_b, const Vec<D>& v_b, double t_b, double r_sum) {
  const bool swap = id_b < id_a;
  const Vec<D>& xp = swap ? x_b : x_a;
  const Vec<D>& vp = swap ? v_b : v_a;
  const double tp = swap ? t_b : t_a;
  const Vec<D>& xq = swap ? x_a : x_b;
  const Vec<D>& vq = swap ? v_a : v_b;
  const double tq = swap ? t_a : t_b;
  const double t0 = tp > tq ? tp : tq;
  const Vec<D> r = (xp + (t0 - tp) * vp) - (xq + (t0 - tq) * vq);
  return t0 + time_to_contact<D>(r, vp - vq, r_sum);
}

// predict_pair for `B` pairs (a, b_q) at once, q = 0 .. B-1: the same
// operations on the same operands, with the cases of time_to_contact
// selected at the end instead of branched on, so that a compiler can run the
// lanes as one vector (without errno semantics for sqrt, -fno-math-errno;
// the TUs of the hard-sphere stepper are built so). `b` gives lane q's
// partner: b.id(q), b.x(q, k), b.v(q, k), b.t(q) and b.r_sum(q) (= R_a +
// R_b), read inside the lane loop (gathered, not staged through memory).
// The bits are those of predict_pair (tests/test_hard_sphere_law.cpp): the
// sqrt and the division of a lane whose outcome is another case are
// computed but not used.
template <int D, int B, class Partners>
KOKKOS_INLINE_FUNCTION void predict_pairs(int id_a, const Vec<D>& x_a, const Vec<D>& v_a, double t_a,
                                          const Partners& b_, double* out) {
  for (int q = 0; q < B; ++q) {
    const bool swap = b_.id(q) < id_a;
    Vec<D> xp, vp, xq, vq;
    for (int k = 0; k < D; ++k) {
      const double xb = b_.x(q, k), vb = b_.v(q, k);
      xp.c[k] = swap ? xb : x_a.c[k];
      vp.c[k] = swap ? vb : v_a.c[k];
      xq.c[k] = swap ? x_a.c[k] : xb;
      vq.c[k] = swap ? v_a.c[k] : vb;
    }
    const double tb = b_.t(q);
    const double tp = swap ? tb : t_a;
    const double tq = swap ? t_a : tb;
    const double t0 = tp > tq ? tp : tq;
    const Vec<D> r = (xp + (t0 - tp) * vp) - (xq + (t0 - tq) * vq);
    const Vec<D> v = vp - vq;
    const double sigma = b_.r_sum(q);
    // time_to_contact(r, v, sigma)
    const double b = dot(r, v);
    const double a = dot(v, v);
    const double rr = dot(r, r);
    const double c = rr - sigma * sigma;
    const Spin<D> rxv = torque_of(r, v);
    const double disc = a * (sigma * sigma) - dot(rxv, rxv);
    const double root = c / (sqrt_(disc < 0.0 ? 0.0 : disc) - b);  // the outcome only when disc >= 0
    const bool receding = !(b < 0.0) | (b * b <= (kTangentialTolerance * kTangentialTolerance) * (a * rr));
    const bool touching = c <= 0.0;
    const bool misses = !touching & (disc < 0.0);
    const double s = touching ? 0.0 : root;
    out[q] = t0 + ((receding | misses) ? no_event() : s);
  }
}

// Absolute time at which particle a (position x at time t_ref, velocity v,
// radius R) touches the plane x[axis] = position (eq 2.32). `into` = +1 when
// the wall lies on the high side of the particle (it moves towards it with
// v[axis] > 0), -1 on the low side; the wall normal of hard_sphere_collide_wall
// is then into * e_axis (wall code 2*axis + side of the box: into = -1 for
// side 0, +1 for side 1). Approaching and touching or overlapping: t_ref;
// receding or parallel: no_event().
template <int D>
KOKKOS_INLINE_FUNCTION double predict_wall(const Vec<D>& x, const Vec<D>& v, double t_ref, double radius, int axis,
                                           double position, int into) {
  const double u = into * v[axis];
  if (!(u > 0.0)) return no_event();
  const double gap = into * (position - x[axis]) - radius;
  if (gap <= 0.0) return t_ref;
  return t_ref + gap / u;
}

// predict_wall for the 2 D walls of the box [0, length] at once (wall
// w = 2 axis + side, as in the event processor): the same operations, the
// cases selected at the end (vector lanes, as predict_pairs).
template <int D>
KOKKOS_INLINE_FUNCTION void predict_box_walls(const Vec<D>& x, const Vec<D>& v, double t_ref, double radius,
                                              const double* length, double* out) {
  for (int w = 0; w < 2 * D; ++w) {
    const int axis = w / 2, side = w % 2;
    const int into = side ? 1 : -1;
    const double position = side ? length[axis] : 0.0;
    const double u = into * v[axis];
    const double gap = into * (position - x[axis]) - radius;
    const double later = t_ref + gap / (u > 0.0 ? u : 1.0);  // the outcome only when u > 0
    out[w] = !(u > 0.0) ? no_event() : (gap <= 0.0 ? t_ref : later);
  }
}

}  // namespace dpm
