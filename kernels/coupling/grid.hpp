#pragma once
// The gas grid as the coupling kernels see it (thesis ch. 2 §6, ch. 3 §6).
// Label family: dpm::coupling.
//
// The gas grid has nx x ny interior cells of dx x dy (cell (i, j),
// i = 1..nx, j = 1..ny, centre ((i - 1/2) dx, (j - 1/2) dy)); u lives on the
// vertical faces x = i dx of row j, v on the horizontal faces y = j dy of
// column i, in the gas solver's index space (kernels/common/gas_grid.hpp),
// so that the fields cross as whole arrays. Each quantity is interpolated from, and
// the reaction spread to, the grid of points it lives on, by the area
// weights of eqs 2.71-2.72 (kernels/laws/void_fraction.hpp, axis_weight):
//   eps, rho_g   cell centres   i = 1..nx,     j = 1..ny
//   u, dp/dx     u faces        i = 1..nx - 1, j = 1..ny
//   v, dp/dy     v faces        i = 1..nx,     j = 1..ny - 1
// The boundary faces (walls, influx, the top) carry prescribed or derived
// values that a source cannot change: their weight goes to the nearest inner
// face, so that every particle's weights sum to 1 on every grid and the
// momentum the particles lose is the momentum the gas receives.
#include <math.h>
#include <Kokkos_Macros.hpp>

#include "kernels/common/gas_grid.hpp"
#include "kernels/laws/void_fraction.hpp"

namespace dpm {

// The gas grid (its cell, face and node indices) with what the
// interpolation and the deposition need.
struct CouplingGrid : GasGrid {
  double inv_dx = 1.0, inv_dy = 1.0;
  double depth = 0.0;  // 3-D: the bed depth (cell volume dx dy depth); 2-D: 0 (virtual depth per particle, eq 3.12)

  // the axes (laws/void_fraction.hpp): centres and inner faces in x and y
  KOKKOS_INLINE_FUNCTION AxisWeight centre_x(double x) const { return centre_axis_weight(x, dx, inv_dx, nx); }
  KOKKOS_INLINE_FUNCTION AxisWeight centre_y(double y) const { return centre_axis_weight(y, dy, inv_dy, ny); }
  KOKKOS_INLINE_FUNCTION AxisWeight face_x(double x) const { return face_axis_weight(x, inv_dx, nx); }
  KOKKOS_INLINE_FUNCTION AxisWeight face_y(double y) const { return face_axis_weight(y, inv_dy, ny); }
  // area weights on the three grids (see the file header)
  KOKKOS_INLINE_FUNCTION GridWeights cell_weights(double x, double y) const {
    return grid_weights(centre_x(x), centre_y(y));
  }
  KOKKOS_INLINE_FUNCTION GridWeights u_weights(double x, double y) const {
    return grid_weights(face_x(x), centre_y(y));
  }
  KOKKOS_INLINE_FUNCTION GridWeights v_weights(double x, double y) const {
    return grid_weights(centre_x(x), face_y(y));
  }
  // the cell (i 1..nx, j 1..ny) that holds a coordinate; outside the box the
  // edge cell
  KOKKOS_INLINE_FUNCTION int cell_i(double x) const {
    return clamp_cell(static_cast<int>(::floor(x * inv_dx)) + 1, nx);
  }
  KOKKOS_INLINE_FUNCTION int cell_j(double y) const {
    return clamp_cell(static_cast<int>(::floor(y * inv_dy)) + 1, ny);
  }
  KOKKOS_INLINE_FUNCTION static int clamp_cell(int c, int n) { return c < 1 ? 1 : (c > n ? n : c); }
  KOKKOS_INLINE_FUNCTION GridWeights node_weights(double x, double y) const {
    return grid_weights(axis_weight(x, 0.0, inv_dx, 0, nx), axis_weight(y, 0.0, inv_dy, 0, ny));
  }
};

template <class Field>
KOKKOS_INLINE_FUNCTION double interpolate(const GridWeights& g, const Field& q) {
  return g.w[0][0] * q(g.i, g.j) + g.w[1][0] * q(g.i + 1, g.j) + g.w[1][1] * q(g.i + 1, g.j + 1) +
         g.w[0][1] * q(g.i, g.j + 1);
}

}  // namespace dpm
