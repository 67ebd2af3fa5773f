#pragma once
// The gas fields the coupling kernels read and write, on the particles'
// memory space. Label family: dpm::coupling.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/coupling/grid.hpp"

namespace dpm {
// Gas fields on the particles' memory space, copied from the host solver once
// per use (core/gas_coupling.hpp).
template <class Space>
struct GasFields {
  using mem = typename Space::memory_space;
  Kokkos::View<double*, mem> eps, rho;  // cells
  Kokkos::View<double*, mem> u, dpdx;   // u faces
  Kokkos::View<double*, mem> v, dpdy;   // v faces
  Kokkos::View<double*, mem> bu, su;  // u faces: implicit exchange coefficient (kg/(m^3 s)) and explicit source (N/m^3)
  Kokkos::View<double*, mem> bv, sv;  // v faces
  Kokkos::View<double*, mem>
      curl;  // grid nodes (i, j), i = 0..nx, j = 0..ny: gas vorticity dv/dx - du/dy (lift effects only)
  Kokkos::View<double*, mem> solid;  // cells: particle area (2-D) or volume (3-D) in the cell
  // (row, cell): the solid in units of 2^-50 of the cell, one row per chunk
  // of the binning (kernels/binning.hpp; bin_and_deposit); 0 between deposits
  Kokkos::View<unsigned long long**, Kokkos::LayoutRight, mem> solid_fixed;
  void allocate_curl(const CouplingGrid& g) { curl = decltype(curl)("dpm::coupling::curl", g.nodes()); }
  void allocate(const CouplingGrid& g) {
    eps = decltype(eps)("dpm::coupling::eps", g.cells());
    rho = decltype(rho)("dpm::coupling::rho", g.cells());
    solid = decltype(solid)("dpm::coupling::solid", g.cells());
    u = decltype(u)("dpm::coupling::u", g.ufaces());
    dpdx = decltype(dpdx)("dpm::coupling::dpdx", g.ufaces());
    bu = decltype(bu)("dpm::coupling::bu", g.ufaces());
    su = decltype(su)("dpm::coupling::su", g.ufaces());
    v = decltype(v)("dpm::coupling::v", g.vfaces());
    dpdy = decltype(dpdy)("dpm::coupling::dpdy", g.vfaces());
    bv = decltype(bv)("dpm::coupling::bv", g.vfaces());
    sv = decltype(sv)("dpm::coupling::sv", g.vfaces());
    solid_fixed = decltype(solid_fixed)("dpm::coupling::solid_fixed", bin_rows<Space>(), g.cells());
  }
  std::size_t bytes() const {
    return (eps.span() + rho.span() + solid.span() + u.span() + dpdx.span() + bu.span() + su.span() + v.span() +
            dpdy.span() + bv.span() + sv.span() + curl.span()) *
               sizeof(double) +
           solid_fixed.span() * sizeof(unsigned long long);
  }
};

}  // namespace dpm
