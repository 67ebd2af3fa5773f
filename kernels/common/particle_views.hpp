#pragma once
// Particle state as a structure of arrays in Kokkos Views (DESIGN §4).
#include <Kokkos_Core.hpp>
#include <utility>

#include "kernels/laws/vec.hpp"

namespace dpm {

template <class Space, int D>
struct ParticleViews {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Kokkos::View<double* [D], mem> x;  // position, m
  Kokkos::View<double* [D], mem> v;  // velocity, m/s
  Kokkos::View<double* [R], mem> w;  // angular velocity, 1/s
  Kokkos::View<double* [D], mem> f;  // contact force of the last evaluation, N
  Kokkos::View<double* [R], mem> t;  // contact torque of the last evaluation, N m
  Kokkos::View<double*, mem> radius, mass;
  Kokkos::View<double*, mem> work;  // accumulated work of contact forces, J (energy ledger)
  Kokkos::View<int*, mem> species;
  Kokkos::View<int*, mem> id;  // stable id
  long size() const { return static_cast<long>(radius.extent(0)); }

  void allocate(long n) {
    x = decltype(x)("dpm::particles::x", n);
    v = decltype(v)("dpm::particles::v", n);
    w = decltype(w)("dpm::particles::w", n);
    f = decltype(f)("dpm::particles::f", n);
    t = decltype(t)("dpm::particles::t", n);

    radius = decltype(radius)("dpm::particles::radius", n);
    mass = decltype(mass)("dpm::particles::mass", n);
    work = decltype(work)("dpm::particles::work", n);
    species = decltype(species)("dpm::particles::species", n);
    id = decltype(id)("dpm::particles::id", n);
  }
  std::size_t bytes() const {
    return (x.span() + v.span() + f.span() + w.span() + t.span()) * sizeof(double) +
           radius.span() * sizeof(double) * 3 + species.span() * sizeof(int) * 2;
  }
};

// Rows of C values of a View<T*[C]> as a bare pointer with the row length a
// compile-time constant: a(i, k) is p[i * C + k]. The Views here are
// allocated unpadded (LayoutRight, no AllowPadding), so this is the same
// element; the hot kernels use it to drop the View's run-time stride from
// every index. Host and device alike.
template <class T, int C>
struct Rows {
  T* p = nullptr;
  Rows() = default;
  template <class V>
  explicit Rows(const V& v) : p(v.data()) {
    static_assert(V::rank == 2, "Rows: a View<T*[C]>");
    if (v.extent(0) > 1 && v.stride_0() != static_cast<size_t>(C))
      Kokkos::abort("dpm::Rows: a padded view (row stride differs from its length)");
  }
  KOKKOS_FORCEINLINE_FUNCTION T& operator()(int i, int k) const { return p[i * C + k]; }
};

template <int D, class View>
KOKKOS_INLINE_FUNCTION Vec<D> load(const View& a, int i) {
  Vec<D> r;
  for (int k = 0; k < D; ++k) r.c[k] = a(i, k);
  return r;
}
template <int D, class View>
KOKKOS_INLINE_FUNCTION void store(const View& a, int i, const Vec<D>& r) {
  for (int k = 0; k < D; ++k) a(i, k) = r.c[k];
}

}  // namespace dpm
