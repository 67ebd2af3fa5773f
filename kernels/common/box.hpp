#pragma once
// The box of a scene, [0, length] on each axis, and its walls as both
// particle models number them: wall code 2*axis + side, side 0 the wall at
// coordinate 0 and side 1 the wall at the box length (2-D: left, right,
// bottom, top; 3-D adds back, front). A list entry names a wall as the
// pseudo-partner index -1 - wall.
#include <Kokkos_Macros.hpp>

#include "kernels/laws/vec.hpp"

namespace dpm {

// Outlets ([[particles.outlets]], docs/scenes.md): wall w is open where the
// centre of a particle lies over [lo[w], hi[w]) along the wall's first
// tangential axis (x, or y for the left and right walls); there the wall
// exerts nothing and the particle leaves the box. lo = hi: closed.
struct OpenWalls {
  double lo[6] = {0, 0, 0, 0, 0, 0};
  double hi[6] = {0, 0, 0, 0, 0, 0};
  bool any = false;
};

KOKKOS_INLINE_FUNCTION int wall_tangent_axis(int w) { return w / 2 == 0 ? 1 : 0; }
// Whether wall w lets a particle at coordinate `along` (on
// wall_tangent_axis(w)) pass.
KOKKOS_INLINE_FUNCTION bool wall_open(const OpenWalls& o, int w, double along) {
  return o.any && along >= o.lo[w] && along < o.hi[w];
}

struct BoxGeometry {
  double length[3] = {0, 0, 0};
  OpenWalls open;
};

// The distance from a centre at coordinate `c` on wall w's axis to the wall,
// `t` its coordinate on wall_tangent_axis(w); 1e300 (no contact) where the
// wall is open there.
KOKKOS_INLINE_FUNCTION double wall_gap(const BoxGeometry& b, int w, double c, double t) {
  if (wall_open(b.open, w, t)) return 1e300;
  return (w % 2 == 0) ? c : b.length[w / 2] - c;
}

KOKKOS_INLINE_FUNCTION int wall_partner(int wall) { return -1 - wall; }
KOKKOS_INLINE_FUNCTION int partner_wall(int partner) { return -1 - partner; }

// Unit normal from a particle into wall `w` (code 2*axis + side).
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> wall_normal(int w) {
  Vec<D> n = Vec<D>::zero();
  n[w / 2] = (w % 2 == 0) ? -1.0 : 1.0;
  return n;
}

}  // namespace dpm
