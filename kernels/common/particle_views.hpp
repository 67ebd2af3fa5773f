#pragma once
// Particle state as a structure of arrays in Kokkos Views
// (docs/architecture.md). The vector fields declare their layout: row-major
// (LayoutRight) by default on every backend, so that nothing depends on the
// backend's default (LayoutLeft on a GPU); the kernels take either layout
// (tests/kernels/test_layouts.cpp requires the same bits with LayoutLeft).
#include <Kokkos_Core.hpp>
#include <type_traits>
#include <utility>

#include "kernels/laws/vec.hpp"

namespace dpm {

template <class Space, int D, class Layout = Kokkos::LayoutRight>
struct ParticleViews {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  using layout = Layout;
  Kokkos::View<double* [D], Layout, mem> x;  // position, m
  Kokkos::View<double* [D], Layout, mem> v;  // velocity, m/s
  Kokkos::View<double* [R], Layout, mem> w;  // angular velocity, 1/s
  Kokkos::View<double* [D], Layout, mem> f;  // contact force of the last evaluation, N
  Kokkos::View<double* [R], Layout, mem> t;  // contact torque of the last evaluation, N m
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
// compile-time constant, for the hot kernels, which so drop the View's
// run-time stride from every index. LayoutRight: a(i, k) is p[i * C + k];
// LayoutLeft: p[i + k * s], s the column stride. The Views here are
// allocated unpadded (no AllowPadding), which the constructor checks.
// Host and device alike.
template <class T, int C, class Layout = Kokkos::LayoutRight>
struct Rows;

template <class T, int C>
struct Rows<T, C, Kokkos::LayoutRight> {
  T* p = nullptr;
  Rows() = default;
  template <class V>
  explicit Rows(const V& v) : p(v.data()) {
    static_assert(V::rank == 2, "Rows: a View<T*[C]>");
    static_assert(std::is_same<typename V::array_layout, Kokkos::LayoutRight>::value, "Rows: a LayoutRight view");
    if (v.extent(0) > 1 && v.stride_0() != static_cast<size_t>(C))
      Kokkos::abort("dpm::Rows: a padded view (row stride differs from its length)");
  }
  KOKKOS_FORCEINLINE_FUNCTION T& operator()(int i, int k) const { return p[i * C + k]; }
};

template <class T, int C>
struct Rows<T, C, Kokkos::LayoutLeft> {
  T* p = nullptr;
  long s = 0;  // the column stride
  Rows() = default;
  template <class V>
  explicit Rows(const V& v) : p(v.data()), s(static_cast<long>(v.stride_1())) {
    static_assert(V::rank == 2, "Rows: a View<T*[C]>");
    static_assert(std::is_same<typename V::array_layout, Kokkos::LayoutLeft>::value, "Rows: a LayoutLeft view");
    if (v.extent(0) > 1 && v.stride_0() != 1) Kokkos::abort("dpm::Rows: a strided view");
  }
  KOKKOS_FORCEINLINE_FUNCTION T& operator()(int i, int k) const { return p[i + k * s]; }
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
