#pragma once
// A made-up gas state for the coupling kernels' tests: smooth fields whose
// value changes from element to element, so that a wrong index shows.
#include <Kokkos_Core.hpp>

#include <cmath>

#include "kernels/coupling/fields.hpp"

namespace dpm::test {

// Element k of a 1-D view set to a + b sin(0.7 k).
template <class V>
void fill_wave(const V& view, double a, double b) {
  auto h = Kokkos::create_mirror_view(view);
  for (size_t k = 0; k < h.extent(0); ++k) h(k) = a + b * std::sin(0.7 * k);
  Kokkos::deep_copy(view, h);
}

// The gas density (~1.2 kg/m^3), velocities (u ~0.1, v ~0.8 m/s) and gauge
// pressure (~500 Pa) of the coupling fields.
template <class Space>
void made_up_gas(GasFields<Space>& f) {
  fill_wave(f.rho, 1.2, 0.01);
  fill_wave(f.u, 0.1, 0.3);
  fill_wave(f.v, 0.8, 0.4);
  fill_wave(f.p, 500.0, 40.0);
}

}  // namespace dpm::test
