#pragma once
// The gas fields the coupling kernels read and write, on the particles'
// memory space. Label family: dpm::coupling.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/coupling/grid.hpp"

namespace dpm {
// Gas fields on the particles' memory space, in the gas solver's index
// space (kernels/common/gas_grid.hpp): whole arrays copied from and to the
// host solver once per use (core/steppers/coupling_stage.hpp).
template <class Space>
struct GasFields {
  using mem = typename Space::memory_space;
  Kokkos::View<double*, mem> eps, rho;  // cells
  Kokkos::View<double*, mem> p;         // cells: the gauge pressure, whose differences are grad p
  Kokkos::View<double*, mem> u, v;      // u and v faces (with the ghost values: the lift's vorticity needs them)
  Kokkos::View<double*, mem> bu, su;  // u faces: implicit exchange coefficient (kg/(m^3 s)) and explicit source (N/m^3)
  Kokkos::View<double*, mem> bv, sv;  // v faces
  Kokkos::View<double*, mem> solid;   // cells: particle area (2-D) or volume (3-D) in the cell
  // (row, cell): the solid in units of 2^-50 of the cell, one row per chunk
  // of the binning (kernels/common/binning.hpp; bin_and_deposit); 0 between deposits
  Kokkos::View<unsigned long long**, Kokkos::LayoutRight, mem> solid_fixed;
  void allocate(const CouplingGrid& g) {
    eps = decltype(eps)("dpm::coupling::eps", g.cells());
    rho = decltype(rho)("dpm::coupling::rho", g.cells());
    p = decltype(p)("dpm::coupling::p", g.cells());
    solid = decltype(solid)("dpm::coupling::solid", g.cells());
    u = decltype(u)("dpm::coupling::u", g.ufaces());
    bu = decltype(bu)("dpm::coupling::bu", g.ufaces());
    su = decltype(su)("dpm::coupling::su", g.ufaces());
    v = decltype(v)("dpm::coupling::v", g.vfaces());
    bv = decltype(bv)("dpm::coupling::bv", g.vfaces());
    sv = decltype(sv)("dpm::coupling::sv", g.vfaces());
    solid_fixed = decltype(solid_fixed)("dpm::coupling::solid_fixed", bin_rows<Space>(), g.cells());
  }
  std::size_t bytes() const {
    return (eps.span() + rho.span() + p.span() + solid.span() + u.span() + bu.span() + su.span() + v.span() +
            bv.span() + sv.span()) *
               sizeof(double) +
           solid_fixed.span() * sizeof(unsigned long long);
  }
};

}  // namespace dpm
