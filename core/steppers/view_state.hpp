#pragma once
// Kokkos views and the particle state to and from a checkpoint
// (core/output/state_file.hpp, docs/output.md). A view is stored with its
// extents and its elements in the order of its layout (row-major for the
// LayoutRight views of the state), and read back into a view of the same
// type: one whose first extent differs (a neighbour list that has grown) is
// reallocated.
#include <Kokkos_Core.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "core/output/state_file.hpp"
#include "kernels/common/particle_views.hpp"

namespace dpm {

template <class V>
void save_view(StateWriter& w, const std::string& name, const V& v) {
  using T = typename V::non_const_value_type;
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<std::uint64_t> dims;
  for (unsigned r = 0; r < static_cast<unsigned>(V::rank); ++r) dims.push_back(v.extent(r));
  if (v.span() != v.size())
    throw std::runtime_error("checkpoint: view '" + name + "' is padded; the state views are allocated unpadded");
  w.put_raw(name, StateTypeOf<T>::value, h.data(), dims);
}

template <class V>
void load_view(const StateReader& r, const std::string& name, V& v) {
  using T = typename V::non_const_value_type;
  const std::vector<std::uint64_t> dims = r.dims(name);
  if (dims.size() != static_cast<std::size_t>(V::rank))
    throw std::runtime_error("the checkpoint " + r.path() + ": '" + name + "' has rank " + std::to_string(dims.size()) +
                             ", this build's state " + std::to_string(V::rank));
  if (v.extent(0) != dims[0]) {
    const std::string label = v.label().empty() ? "dpm::state::" + name : v.label();
    v = V(Kokkos::view_alloc(Kokkos::WithoutInitializing, label), dims[0]);
  }
  for (unsigned k = 1; k < static_cast<unsigned>(V::rank); ++k)
    if (v.extent(k) != dims[k])
      throw std::runtime_error("the checkpoint " + r.path() + ": '" + name + "' has extent " + std::to_string(dims[k]) +
                               " in dimension " + std::to_string(k) + ", this build " + std::to_string(v.extent(k)));
  auto h = Kokkos::create_mirror_view(v);
  r.get_raw(name, StateTypeOf<T>::value, h.data(), h.size());
  Kokkos::deep_copy(v, h);
}

// One item of a state, saved or restored by the same list of items (the
// steppers' for_each_state, particle_state below): a view, a std::vector
// or a scalar, written with a StateWriter or read with a StateReader.
template <class V>
std::enable_if_t<Kokkos::is_view<V>::value> state_item(StateWriter& w, const std::string& name, const V& v) {
  save_view(w, name, v);
}
template <class V>
std::enable_if_t<Kokkos::is_view<V>::value> state_item(const StateReader& r, const std::string& name, V& v) {
  load_view(r, name, v);
}
template <class T>
std::enable_if_t<!Kokkos::is_view<T>::value> state_item(StateWriter& w, const std::string& name, const T& v) {
  w.put(name, v);
}
template <class T>
std::enable_if_t<!Kokkos::is_view<T>::value> state_item(const StateReader& r, const std::string& name, T& v) {
  r.get(name, v);
}

// Every array of the particle state (kernels/common/particle_views.hpp);
// A is a StateWriter (P const) or a const StateReader.
template <class A, class P>
void particle_state(A& a, P& p) {
  state_item(a, "particles/x", p.x);
  state_item(a, "particles/v", p.v);
  state_item(a, "particles/w", p.w);
  state_item(a, "particles/f", p.f);
  state_item(a, "particles/t", p.t);
  state_item(a, "particles/radius", p.radius);
  state_item(a, "particles/mass", p.mass);
  state_item(a, "particles/work", p.work);
  state_item(a, "particles/species", p.species);
  state_item(a, "particles/id", p.id);
}

}  // namespace dpm
