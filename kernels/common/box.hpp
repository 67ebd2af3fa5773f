#pragma once
// The box of a scene, [0, length] on each axis, and its walls as both
// particle models number them: wall code 2*axis + side, side 0 the wall at
// coordinate 0 and side 1 the wall at the box length (2-D: left, right,
// bottom, top; 3-D adds back, front). A list entry names a wall as the
// pseudo-partner index -1 - wall.
#include <Kokkos_Macros.hpp>

#include "kernels/laws/vec.hpp"

namespace dpm {

struct BoxGeometry {
  double length[3] = {0, 0, 0};
};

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
