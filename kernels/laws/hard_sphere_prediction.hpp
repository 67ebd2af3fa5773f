#pragma once
// Hard-sphere collision-time prediction (thesis ch. 2 §2.3, eqs 2.31-2.32):
// free flight at constant velocity (gravity and drag act as kicks at the
// start of a time step). Pure functions: no Views, no loops. The sign
// convention is kernels/laws/hard_sphere.hpp's.
#include <math.h>

#include "kernels/laws/vec.hpp"

namespace dpm {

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
// The bits are those of predict_pair (tests/laws/test_hard_sphere_law.cpp): the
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
