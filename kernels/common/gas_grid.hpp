#pragma once
// The index space of the 2-D staggered gas grid (thesis ch. 3 §4), shared
// by the gas solver (core/gas/) and the coupling kernels (kernels/coupling/),
// so that fields cross between them as whole arrays.
//
// nx x ny interior cells of dx x dy on [0, width] x [0, height]; cell (i, j),
// i = 1..nx, j = 1..ny, has its centre at ((i - 1/2) dx, (j - 1/2) dy); cells
// i = 0, nx + 1 and j = 0, ny + 1 are the ghost layer. u(i, j) lives on the
// vertical face x = i dx of row j (between cells i and i + 1), v(i, j) on the
// horizontal face y = j dy of column i (between cells j and j + 1); nodes
// (i, j) are the grid points x = i dx, y = j dy. Ranges stored:
//   cells   i = 0..nx+1,  j = 0..ny+1
//   u faces i = -1..nx+1, j = 0..ny+1   (axis 0: faces normal to x)
//   v faces i = 0..nx+1,  j = -1..ny+1  (axis 1: faces normal to y)
//   nodes   i = 0..nx,    j = 0..ny
// Rows are contiguous (x fastest).
#include <Kokkos_Macros.hpp>

namespace dpm {

struct GasGrid {
  int nx = 2, ny = 2;
  double dx = 1.0, dy = 1.0;

  KOKKOS_INLINE_FUNCTION int cell(int i, int j) const { return j * (nx + 2) + i; }
  KOKKOS_INLINE_FUNCTION int uface(int i, int j) const { return j * (nx + 3) + (i + 1); }
  KOKKOS_INLINE_FUNCTION int vface(int i, int j) const { return (j + 1) * (nx + 2) + i; }
  KOKKOS_INLINE_FUNCTION int node(int i, int j) const { return j * (nx + 1) + i; }
  // the face normal to `axis` (0: u, 1: v)
  KOKKOS_INLINE_FUNCTION int face(int axis, int i, int j) const { return axis == 0 ? uface(i, j) : vface(i, j); }
  // index steps of one cell along axis 0 and 1 in each array
  KOKKOS_INLINE_FUNCTION int cell_step(int axis) const { return axis == 0 ? 1 : nx + 2; }
  KOKKOS_INLINE_FUNCTION int face_step(int face_axis, int axis) const {
    return axis == 0 ? 1 : (face_axis == 0 ? nx + 3 : nx + 2);
  }
  KOKKOS_INLINE_FUNCTION int node_step(int axis) const { return axis == 0 ? 1 : nx + 1; }
  // cells along an axis, and the spacing
  KOKKOS_INLINE_FUNCTION int n(int axis) const { return axis == 0 ? nx : ny; }
  KOKKOS_INLINE_FUNCTION double h(int axis) const { return axis == 0 ? dx : dy; }

  int cells() const { return (nx + 2) * (ny + 2); }
  int ufaces() const { return (nx + 3) * (ny + 2); }
  int vfaces() const { return (nx + 2) * (ny + 3); }
  int faces(int axis) const { return axis == 0 ? ufaces() : vfaces(); }
  int nodes() const { return (nx + 1) * (ny + 1); }
};

}  // namespace dpm
