#pragma once
// Bubble diagnostic (thesis ch. 5, Figs 5.6-5.7): the size of the gas bubble
// that holds a given point of the bed, and the bubbles of the whole bed (the
// largest of them for a probe with at = "largest"), from the gas solver's
// void fraction. Host code, evaluated at the series rows of a [[probes]]
// kind = "bubble" entry (docs/scenes.md) and at its report times, and by
// tests of the bubble scene.
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/scene/scene.hpp"

namespace dpm {

// The equivalent diameter sqrt(4 A / pi), m, of the bubble at (x, y): the
// region of interior gas cells with void fraction above `threshold` that is
// connected (through shared faces, 4-neighbour) to the cell holding (x, y);
// A is its area, the cells' count times dx dy. 0 when that cell is not above
// the threshold. A point on a cell face belongs to the cell above / to the
// right; points outside the grid are clamped to the nearest interior cell.
double bubble_equivalent_diameter(const GasSolver& gas, double x, double y, double threshold);

// A connected region of interior gas cells above a void-fraction threshold
// (4-neighbour, as above).
struct BubbleRegion {
  long cells = 0;                  // 0: no such region
  double equivalent_diameter = 0;  // sqrt(4 A / pi), m, A = cells dx dy
  double x = 0, y = 0;             // mean of its cells' centres, m
  double bottom = 0, top = 0;      // lowest and highest cell faces it spans, m
};

// The regions above `threshold` of the whole grid, split into the freeboard
// and the bubbles in the bed. The freeboard is every cell connected to the
// top row of cells: the gas above the bed surface, open to the outlet, which
// is above any bubble threshold too; a bubble that has broken through the
// surface joins it and is no longer a bubble. Every other region is a bubble
// inside the bed (it may touch the distributor, as a bubble forming at an
// orifice does, or a side wall).
struct BedBubbles {
  BubbleRegion freeboard;             // cells 0 when the top row holds no cell above the threshold
  std::vector<BubbleRegion> bubbles;  // largest first; equal sizes bottom-up (by their lowest, then leftmost cell)
};
BedBubbles find_bubbles(const GasSolver& gas, double threshold);

// The largest bubble in the bed: find_bubbles(gas, threshold).bubbles[0],
// or a region of 0 cells (diameter 0) when the bed holds none.
BubbleRegion largest_bubble(const GasSolver& gas, double threshold);

// The series value of a probe: the gas pressure at its position (Pa,
// kind = "pressure") or the equivalent bubble diameter (m, kind = "bubble"):
// of the bubble that holds its position (at = "position") or of the largest
// bubble in the bed (at = "largest"), 0 when there is none.
double probe_value(const GasSolver& gas, const ProbeSpec& probe);

}  // namespace dpm
