#pragma once
// A change of the particle set between two steps (particles removed at an
// outlet, particles fed in; core/steppers/open_boundaries.hpp) as an index
// map, and the per-particle arrays carried through it. The survivors keep
// their order (a stable compaction): the index order stays the id order,
// which the pair ownership of both lists and the hard-sphere event order
// rest on (kernels/soft_sphere/contact_list.hpp,
// kernels/hard_sphere/event_order.hpp). New particles follow the survivors.
#include <Kokkos_Core.hpp>

#include <vector>

namespace dpm {

template <class Space>
struct ParticleResize {
  using mem = typename Space::memory_space;
  // [n_old]: the new index of a survivor, -1 for a removed particle; empty
  // when nothing was removed (the identity)
  Kokkos::View<int*, mem> map;
  std::vector<int> removed;  // the removed particles' old indices, ascending
  long n_old = 0;
  long kept = 0;   // survivors: new indices [0, kept)
  long n_new = 0;  // the new count: new particles at [kept, n_new)
  bool changed() const { return n_new != n_old || kept != n_old; }
};

// The map of a stable compaction by `gone` (1: removed) over n particles.
template <class Space>
ParticleResize<Space> compaction_map(const Kokkos::View<int*, typename Space::memory_space>& gone, long n) {
  ParticleResize<Space> z;
  z.n_old = n;
  z.map = Kokkos::View<int*, typename Space::memory_space>(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::resize::map"), n);
  auto map = z.map;
  long kept = 0;
  Kokkos::parallel_scan(
      "dpm::resize::scan", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
        const bool keep = gone(i) == 0;
        if (final) map(i) = keep ? static_cast<int>(acc) : -1;
        if (keep) ++acc;
      },
      kept);
  z.kept = kept;
  z.n_new = kept;
  if (kept < n) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), z.map);
    for (long i = 0; i < n; ++i)
      if (h(i) < 0) z.removed.push_back(static_cast<int>(i));
  }
  return z;
}

// The rows of v carried through the resize into a view of n_new rows: a
// survivor's row at its new index, the new particles' rows zero. A view of
// another first extent (not allocated) becomes n_new zero rows.
template <class Space, class V>
V remap_rows(const V& v, const ParticleResize<Space>& z) {
  const std::string label = v.label().empty() ? std::string("dpm::resize::rows") : v.label();
  if (v.extent(0) != static_cast<size_t>(z.n_old) || z.n_old == 0) return V(label, z.n_new);
  // (without the zero fill: the survivors' rows are copied, the new rows zeroed below)
  V out(Kokkos::view_alloc(Kokkos::WithoutInitializing, label), z.n_new);
  auto map = z.map;
  const bool identity = map.extent(0) == 0;
  const long cols = static_cast<long>(v.size() / (v.extent(0) > 0 ? v.extent(0) : 1));
  const long kept = z.kept, n_old = z.n_old, end = z.n_old > z.n_new ? z.n_old : z.n_new;
  using T = typename V::non_const_value_type;
  if constexpr (V::rank == 1) {
    Kokkos::parallel_for(
        "dpm::resize::rows", Kokkos::RangePolicy<Space>(0, end), KOKKOS_LAMBDA(const long i) {
          const long to = i >= n_old ? -1 : (identity ? i : map(i));
          if (to >= 0) out(to) = v(i);
          if (i >= kept && i < static_cast<long>(out.extent(0))) out(i) = T();
        });
  } else {
    Kokkos::parallel_for(
        "dpm::resize::rows", Kokkos::RangePolicy<Space>(0, end), KOKKOS_LAMBDA(const long i) {
          const long to = i >= n_old ? -1 : (identity ? i : map(i));
          if (to >= 0)
            for (long k = 0; k < cols; ++k) out(to, k) = v(i, k);
          if (i >= kept && i < static_cast<long>(out.extent(0)))
            for (long k = 0; k < cols; ++k) out(i, k) = T();
        });
  }
  return out;
}

// A host vector carried through the resize (the new particles' entries
// `fill`).
template <class Space, class T>
std::vector<T> remap_host(const std::vector<T>& v, const ParticleResize<Space>& z, T fill = T()) {
  std::vector<T> out;
  if (v.size() != static_cast<size_t>(z.n_old)) return std::vector<T>(static_cast<size_t>(z.n_new), fill);
  out.reserve(static_cast<size_t>(z.n_new));
  size_t r = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (r < z.removed.size() && static_cast<int>(i) == z.removed[r]) {
      ++r;
      continue;
    }
    out.push_back(v[i]);
  }
  out.resize(static_cast<size_t>(z.n_new), fill);
  return out;
}

// The sum of a per-particle scalar over the removed particles, in index
// order (the same bits on every backend).
template <class Space, class V>
double removed_sum(const V& v, const ParticleResize<Space>& z) {
  if (z.removed.empty() || v.extent(0) != static_cast<size_t>(z.n_old)) return 0.0;
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  double s = 0.0;
  for (int i : z.removed) s += h(i);
  return s;
}

}  // namespace dpm
