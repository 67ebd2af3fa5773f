#pragma once
// Small fixed-size vectors for particle physics in 2-D and 3-D.
//
// Vec<D> holds a position, velocity or force. Angular quantities live in
// Spin<D>: a scalar (the z component) in 2-D and a 3-vector in 3-D, so that
// the 2-D model of the thesis (rotation about z only, chapter 2 §3) and the
// 3-D model share one code path.
#include <math.h>
#include <Kokkos_Core.hpp>

namespace dpm {

// Square root usable on host and device with Kokkos 3.4 (Experimental::sqrt)
// and Kokkos 4 (Kokkos::sqrt) alike: the C function is device-callable in CUDA.
KOKKOS_INLINE_FUNCTION double sqrt_(double x) { return ::sqrt(x); }

template <int D>
struct Vec {
  double c[D];
  KOKKOS_INLINE_FUNCTION double& operator[](int i) { return c[i]; }
  KOKKOS_INLINE_FUNCTION const double& operator[](int i) const { return c[i]; }
  KOKKOS_INLINE_FUNCTION static Vec zero() {
    Vec v;
    for (int i = 0; i < D; ++i) v.c[i] = 0.0;
    return v;
  }
};

template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> operator+(const Vec<D>& a, const Vec<D>& b) {
  Vec<D> r;
  for (int i = 0; i < D; ++i) r.c[i] = a.c[i] + b.c[i];
  return r;
}
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> operator-(const Vec<D>& a, const Vec<D>& b) {
  Vec<D> r;
  for (int i = 0; i < D; ++i) r.c[i] = a.c[i] - b.c[i];
  return r;
}
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> operator-(const Vec<D>& a) {
  Vec<D> r;
  for (int i = 0; i < D; ++i) r.c[i] = -a.c[i];
  return r;
}
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> operator*(double s, const Vec<D>& a) {
  Vec<D> r;
  for (int i = 0; i < D; ++i) r.c[i] = s * a.c[i];
  return r;
}
template <int D>
KOKKOS_INLINE_FUNCTION double dot(const Vec<D>& a, const Vec<D>& b) {
  double s = 0.0;
  for (int i = 0; i < D; ++i) s += a.c[i] * b.c[i];
  return s;
}

// Angular velocity / torque: one component in 2-D, three in 3-D.
template <int D>
struct SpinDim {
  static constexpr int value = 3;
};
template <>
struct SpinDim<2> {
  static constexpr int value = 1;
};
template <int D>
using Spin = Vec<SpinDim<D>::value>;

// w x n for an angular vector w and an in-space vector n.
KOKKOS_INLINE_FUNCTION Vec<2> cross(const Vec<1>& w, const Vec<2>& n) {
  Vec<2> r;
  r.c[0] = -w.c[0] * n.c[1];
  r.c[1] = w.c[0] * n.c[0];
  return r;
}
KOKKOS_INLINE_FUNCTION Vec<3> cross(const Vec<3>& a, const Vec<3>& b) {
  Vec<3> r;
  r.c[0] = a.c[1] * b.c[2] - a.c[2] * b.c[1];
  r.c[1] = a.c[2] * b.c[0] - a.c[0] * b.c[2];
  r.c[2] = a.c[0] * b.c[1] - a.c[1] * b.c[0];
  return r;
}
// n x f for two in-space vectors, as an angular quantity (torque).
KOKKOS_INLINE_FUNCTION Vec<1> torque_of(const Vec<2>& n, const Vec<2>& f) {
  Vec<1> r;
  r.c[0] = n.c[0] * f.c[1] - n.c[1] * f.c[0];
  return r;
}
KOKKOS_INLINE_FUNCTION Vec<3> torque_of(const Vec<3>& n, const Vec<3>& f) { return cross(n, f); }

}  // namespace dpm
