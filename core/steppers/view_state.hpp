#pragma once
// Kokkos views and the particle state to and from a checkpoint
// (core/output/state_file.hpp, docs/output.md). A view is stored with its
// extents and its elements in the order of its layout (row-major for the
// LayoutRight views of the state), and read back into a view of the same
// type: one whose first extent differs (a neighbour list that has grown) is
// reallocated.
#include <Kokkos_Core.hpp>
#include <string>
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

// Every array of the particle state (kernels/common/particle_views.hpp).
template <class Space, int D, class Layout>
void save_particle_views(StateWriter& w, const ParticleViews<Space, D, Layout>& p) {
  save_view(w, "particles/x", p.x);
  save_view(w, "particles/v", p.v);
  save_view(w, "particles/w", p.w);
  save_view(w, "particles/f", p.f);
  save_view(w, "particles/t", p.t);
  save_view(w, "particles/radius", p.radius);
  save_view(w, "particles/mass", p.mass);
  save_view(w, "particles/work", p.work);
  save_view(w, "particles/species", p.species);
  save_view(w, "particles/id", p.id);
}

template <class Space, int D, class Layout>
void load_particle_views(const StateReader& r, ParticleViews<Space, D, Layout>& p) {
  load_view(r, "particles/x", p.x);
  load_view(r, "particles/v", p.v);
  load_view(r, "particles/w", p.w);
  load_view(r, "particles/f", p.f);
  load_view(r, "particles/t", p.t);
  load_view(r, "particles/radius", p.radius);
  load_view(r, "particles/mass", p.mass);
  load_view(r, "particles/work", p.work);
  load_view(r, "particles/species", p.species);
  load_view(r, "particles/id", p.id);
}

}  // namespace dpm
