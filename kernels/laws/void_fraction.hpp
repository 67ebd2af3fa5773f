#pragma once
// Pure laws of the particle-gas coupling geometry (thesis ch. 3 §6, ch. 2 §6):
//   * the area of a disc inside a grid cell, exactly (eqs 3.5-3.7), for any
//     number of cells the disc overlaps;
//   * the 2-D to 3-D void-fraction conversion (eq 3.8) and the virtual depth
//     of a 2-D cell (eq 3.12);
//   * the volume of a sphere inside a cell of the 2-D gas grid (the cell
//     spans the whole bed depth): sphere caps (eq 3.9) and the product
//     approximation (eq 3.10);
//   * the area weights of eqs 2.71-2.72 on one staggered grid, the single
//     functor that both interpolates gas fields to a particle and spreads the
//     particle's reaction force back (so that the two cannot drift apart).
// No Views, no loops over particles; tested against quadrature and analytic
// values in tests/laws/test_coupling_laws.cpp.
#include <math.h>
#include <Kokkos_Macros.hpp>

namespace dpm {

constexpr double kPi = 3.14159265358979323846;

// ---- discs (2-D) --------------------------------------------------------

// Area of the disc of radius r centred at the origin beyond the line x = d
// (x > d): r^2 acos(d/r) - d sqrt(r^2 - d^2) (eq 3.6), 0 for d >= r and
// pi r^2 for d <= -r. Here and below 1 - c^2 is formed as (1 - c)(1 + c):
// near a tangent (c -> 1) the sliver is the small difference of the two
// terms, and c * c would lose the c^2 - 1 it differs from 1 by to rounding
// (with a fused multiply-add it does not, so builds with and without FMA
// agree only in this form).
KOKKOS_INLINE_FUNCTION double disc_segment_area(double r, double d) {
  if (d >= r) return 0.0;
  if (d <= -r) return kPi * r * r;
  const double c = d / r;
  return r * r * ::acos(c) - d * r * ::sqrt((1.0 - c) * (1.0 + c));
}

// Area of the disc beyond x = a and beyond y = b (the quarter region
// x > a, y > b). For a, b >= 0 this is eq 3.5,
//   a b - 1/2 r [a sqrt(1-(a/r)^2) + b sqrt(1-(b/r)^2) - r (acos(a/r) - asin(b/r))],
// 0 when the corner (a, b) lies outside the disc; negative a or b reduce to
// it by mirroring: Q(a, b) = S(b) - Q(-a, b), Q(a, b) = S(a) - Q(a, -b).
KOKKOS_INLINE_FUNCTION double disc_corner_area_positive(double r, double a, double b) {
  if (a * a + b * b >= r * r) return 0.0;
  const double ca = a / r, cb = b / r;
  const double q = a * b - 0.5 * r *
                               (a * ::sqrt((1.0 - ca) * (1.0 + ca)) + b * ::sqrt((1.0 - cb) * (1.0 + cb)) -
                                r * (::acos(ca) - ::asin(cb)));
  return q > 0.0 ? q : 0.0;
}
KOKKOS_INLINE_FUNCTION double disc_corner_area(double r, double a, double b) {
  if (a >= 0.0 && b >= 0.0) return disc_corner_area_positive(r, a, b);
  if (a < 0.0 && b >= 0.0) return disc_segment_area(r, b) - disc_corner_area_positive(r, -a, b);
  if (a >= 0.0) return disc_segment_area(r, a) - disc_corner_area_positive(r, a, -b);
  // both negative: S(b) - [S(-a) - Q(-a, -b)]
  return disc_segment_area(r, b) - disc_segment_area(r, -a) + disc_corner_area_positive(r, -a, -b);
}

// Area of the disc of radius r centred at (cx, cy) inside the rectangle
// [x0, x1] x [y0, y1] (eq 3.7's "basic subtractions" in general form:
// inclusion-exclusion of the four corner regions). The areas of the cells of
// a grid that covers the disc sum to pi r^2 up to round-off. A rectangle
// whose nearest point is at r or more from the centre gets exactly 0 (the
// four corner terms of a rectangle diagonal to the disc cancel only to
// round-off, a few 1e-16 pi r^2).
KOKKOS_INLINE_FUNCTION double disc_rectangle_area(double r, double cx, double cy, double x0, double x1, double y0,
                                                  double y1) {
  const double a0 = x0 - cx, a1 = x1 - cx, b0 = y0 - cy, b1 = y1 - cy;
  const double nx = a0 > 0.0 ? a0 : (a1 < 0.0 ? a1 : 0.0);  // nearest point of the rectangle
  const double ny = b0 > 0.0 ? b0 : (b1 < 0.0 ? b1 : 0.0);
  if (nx * nx + ny * ny >= r * r) return 0.0;
  const double s = disc_corner_area(r, a0, b0) - disc_corner_area(r, a1, b0) - disc_corner_area(r, a0, b1) +
                   disc_corner_area(r, a1, b1);
  return s > 0.0 ? s : 0.0;
}

// The areas of a disc of radius r that crosses at most one vertical line
// x = cx + a and one horizontal line y = cy + b (the common case of a
// particle smaller than the cells): s[p][q], p = 0 left of the line (1
// right), q = 0 below (1 above). split_x / split_y: whether the disc
// crosses that line (|a| < r, |b| < r); a line it does not cross leaves
// its side with the whole disc (p or q = 0) and the other with nothing.
// The same quantities as disc_rectangle_area's sixteen corner terms, from
// two segments and the corner between them (eqs 3.5-3.6):
//   far quadrant (beyond |a| and beyond |b|)   Q = corner(|a|, |b|)
//   beyond |a| only                            S(|a|) - Q
//   beyond |b| only                            S(|b|) - Q
//   the rest                                   pi r^2 - S(|a|) - S(|b|) + Q
// with one acos and one sqrt per line: asin(c) = pi/2 - acos(c) and the
// square roots of eq 3.5 are those of the segments. The four sum to pi r^2
// to round-off; round-off below 0 is cut to 0.
KOKKOS_INLINE_FUNCTION void disc_cross_areas(double r, double a, double b, bool split_x, bool split_y, double s[2][2]) {
  const double whole = kPi * r * r;
  s[0][0] = whole;
  s[0][1] = s[1][0] = s[1][1] = 0.0;
  if (!split_x && !split_y) return;
  const double aa = a < 0.0 ? -a : a, bb = b < 0.0 ? -b : b;
  double sa = 0.0, sb = 0.0, ra = 0.0, rb = 0.0, acos_a = 0.0, acos_b = 0.0;
  if (split_x) {
    const double c = aa < r ? aa / r : 1.0;  // a line at r by round-off is a tangent
    ra = ::sqrt((1.0 - c) * (1.0 + c));
    acos_a = ::acos(c);
    sa = r * r * acos_a - aa * r * ra;  // S(|a|), eq 3.6
  }
  if (split_y) {
    const double c = bb < r ? bb / r : 1.0;
    rb = ::sqrt((1.0 - c) * (1.0 + c));
    acos_b = ::acos(c);
    sb = r * r * acos_b - bb * r * rb;
  }
  double q = 0.0;  // eq 3.5 with asin(c) = pi/2 - acos(c)
  if (split_x && split_y && aa * aa + bb * bb < r * r) {
    q = aa * bb - 0.5 * r * (aa * ra + bb * rb - r * (acos_a - (0.5 * kPi - acos_b)));
    if (q < 0.0) q = 0.0;
  }
  // far / near sides: the far side of x is right for a >= 0 (the centre
  // lies left of the line), of y above for b >= 0
  const int fx = a >= 0.0 ? 1 : 0, fy = b >= 0.0 ? 1 : 0;
  double far_far = q, far_near = sa - q, near_far = sb - q, near_near = whole - sa - sb + q;
  if (far_near < 0.0) far_near = 0.0;
  if (near_far < 0.0) near_far = 0.0;
  if (near_near < 0.0) near_near = 0.0;
  if (!split_x) {  // the whole disc lies on the near side of x
    s[0][1 - fy] = near_near;
    s[0][fy] = near_far;
    s[1][0] = s[1][1] = 0.0;
    return;
  }
  if (!split_y) {
    s[1 - fx][0] = near_near;
    s[fx][0] = far_near;
    s[0][1] = s[1][1] = 0.0;
    return;
  }
  s[fx][fy] = far_far;
  s[fx][1 - fy] = far_near;
  s[1 - fx][fy] = near_far;
  s[1 - fx][1 - fy] = near_near;
}

// eq 3.8: eps_3D = 1 - 2 / sqrt(pi sqrt 3) (1 - eps_2D)^(3/2). It maps the
// closest packing of discs (hexagonal, 1 - eps_2D = pi / (2 sqrt 3)) onto the
// closest packing of spheres (FCC, 1 - eps_3D = pi / (3 sqrt 2)).
KOKKOS_INLINE_FUNCTION double void_fraction_3d_from_2d(double eps_2d) {
  const double s = eps_2d < 1.0 ? 1.0 - eps_2d : 0.0;
  return 1.0 - 2.0 / ::sqrt(kPi * ::sqrt(3.0)) * s * ::sqrt(s);
}

// eq 3.12: the virtual depth of a 2-D cell for a particle of diameter d,
// 2 3^(-3/4) d (slightly less than d): V_cell = DX DY 2 3^(-3/4) D_p.
KOKKOS_INLINE_FUNCTION double virtual_depth(double diameter) { return 2.0 * ::pow(3.0, -0.75) * diameter; }

// ---- spheres (3-D particles on the 2-D gas grid) -------------------------

// Volume of the sphere of radius r centred at the origin beyond the plane
// x = d: pi (r - d)^2 (2 r + d) / 3 (eq 3.9, valid for -r <= d <= r).
KOKKOS_INLINE_FUNCTION double sphere_cap_volume(double r, double d) {
  if (d >= r) return 0.0;
  if (d <= -r) return 4.0 / 3.0 * kPi * r * r * r;
  return kPi * (r - d) * (r - d) * (2.0 * r + d) / 3.0;
}

// Fraction of the sphere's volume between the planes x = lo and x = hi
// (relative to its centre): caps by eq 3.9.
KOKKOS_INLINE_FUNCTION double sphere_slab_fraction(double r, double lo, double hi) {
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  const double f = (sphere_cap_volume(r, lo) - sphere_cap_volume(r, hi)) / v;
  return f > 0.0 ? f : 0.0;
}

// Volume of the sphere of radius r centred at (cx, cy) in the cell
// [x0, x1] x [y0, y1] x (whole depth), by the product approximation of eq
// 3.10: V_p f_x f_y with f_x, f_y the fractions of the sphere in the cell's x
// and y slabs. Exact for a sphere that overlaps one or two cells; over the
// cells of a grid that covers the sphere the volumes sum to V_p.
KOKKOS_INLINE_FUNCTION double sphere_cell_volume(double r, double cx, double cy, double x0, double x1, double y0,
                                                 double y1) {
  const double fx = sphere_slab_fraction(r, x0 - cx, x1 - cx);
  if (fx == 0.0) return 0.0;
  const double fy = sphere_slab_fraction(r, y0 - cy, y1 - cy);
  return 4.0 / 3.0 * kPi * r * r * r * fx * fy;
}

// sphere_cell_volume for a sphere that crosses at most one vertical line
// x = cx + a and one horizontal line y = cy + b, in the layout of
// disc_cross_areas (s[p][q], p = 0 left, q = 0 below; an uncrossed line
// leaves everything on side 0): the slab fractions of each axis from one
// cap (eq 3.9), the far side's cap and the near side's rest, and their
// products (eq 3.10).
KOKKOS_INLINE_FUNCTION void sphere_cross_volumes(double r, double a, double b, bool split_x, bool split_y,
                                                 double s[2][2]) {
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  double fx[2] = {1.0, 0.0}, fy[2] = {1.0, 0.0};
  if (split_x) {
    const int far = a >= 0.0 ? 1 : 0;
    fx[far] = sphere_cap_volume(r, a < 0.0 ? -a : a) / v;
    fx[1 - far] = 1.0 - fx[far];
  }
  if (split_y) {
    const int far = b >= 0.0 ? 1 : 0;
    fy[far] = sphere_cap_volume(r, b < 0.0 ? -b : b) / v;
    fy[1 - far] = 1.0 - fy[far];
  }
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) s[p][q] = v * fx[p] * fy[q];
}

// ---- area weighting (eqs 2.71-2.72) ---------------------------------------

// The two points of one axis of a staggered grid that bracket a position,
// and the weight of the upper one: the points are at origin + k h for
// k = lo..hi. Q(s) = (1 - f) Q[k] + f Q[k + 1] with f = (s - s_k) / h is
// eq 2.71 along one axis (DX - d_x over DX, d_x over DX). A position beyond
// the first or last point takes that point alone (its weight goes to the
// nearest point that carries a value): the weights of every particle sum to 1
// on every grid, so what is spread is what is interpolated, and nothing is
// lost to the boundary.
struct AxisWeight {
  int k = 0;       // lower point
  double f = 0.0;  // weight of point k + 1; point k has 1 - f
};
KOKKOS_INLINE_FUNCTION AxisWeight axis_weight(double s, double origin, double inv_h, int lo, int hi) {
  AxisWeight w;
  const double t = (s - origin) * inv_h;
  if (!(t > lo)) {  // also NaN: the caller has rejected non-finite positions
    w.k = lo;
    w.f = 0.0;
    return w;
  }
  if (t >= hi) {
    w.k = hi > lo ? hi - 1 : lo;
    w.f = hi > lo ? 1.0 : 0.0;
    return w;
  }
  int k = static_cast<int>(::floor(t));  // floor, not truncation: lo may be negative (ghost points)
  if (k < lo) k = lo;
  if (k > hi - 1) k = hi - 1;
  w.k = k;
  w.f = t - k;
  return w;
}

// The two kinds of axis of the staggered gas grid of n cells of width h
// (inv_h = 1/h): the cell centres (i - 1/2) h, i = 1..n, and the inner faces
// i h, i = 1..n-1 (the boundary faces carry prescribed values: their weight
// goes to the first inner face). Cell values (eps, rho_g, p) live on centres
// in both directions, u on faces in x and centres in y, v the other way.
KOKKOS_INLINE_FUNCTION AxisWeight centre_axis_weight(double s, double h, double inv_h, int n) {
  return axis_weight(s, -0.5 * h, inv_h, 1, n);
}
KOKKOS_INLINE_FUNCTION AxisWeight face_axis_weight(double s, double inv_h, int n) {
  return axis_weight(s, 0.0, inv_h, 1, n - 1);
}

// The four weights of eq 2.72 on one staggered grid: (i, j) gets
// (1 - fx)(1 - fy), (i+1, j) fx (1 - fy), (i+1, j+1) fx fy, (i, j+1)
// (1 - fx) fy, with A / (DX DY) written as products of the axis fractions.
struct GridWeights {
  int i = 0, j = 0;
  double w[2][2] = {{0, 0}, {0, 0}};  // w[a][b]: point (i + a, j + b)
};
KOKKOS_INLINE_FUNCTION GridWeights grid_weights(const AxisWeight& ax, const AxisWeight& ay) {
  GridWeights g;
  g.i = ax.k;
  g.j = ay.k;
  g.w[0][0] = (1.0 - ax.f) * (1.0 - ay.f);
  g.w[1][0] = ax.f * (1.0 - ay.f);
  g.w[1][1] = ax.f * ay.f;
  g.w[0][1] = (1.0 - ax.f) * ay.f;
  return g;
}

}  // namespace dpm
