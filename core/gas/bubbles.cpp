#include "core/gas/bubbles.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace dpm {

namespace {

// What a flood fill collects of a region: its cells' count, the sums of
// their centres and the lowest and highest row.
struct RegionSums {
  long cells = 0;
  double sum_x = 0, sum_y = 0;
  int j_low = 0, j_high = 0;
};

// Flood fills over faces from the interior cell (i0, j0), which must be above
// the threshold and not yet seen, through the cells above `threshold` that
// are not marked in `seen` (indexed (j - 1) nx + (i - 1)), marks them, and
// adds them to `r` (several fills may add to one region: the freeboard). The
// stack is explicit: a region can hold the whole grid.
void fill(const GasSolver& gas, int i0, int j0, double threshold, std::vector<char>& seen, RegionSums& r) {
  const int nx = gas.nx(), ny = gas.ny();
  auto inside = [&](int i, int j) { return gas.void_fraction_at(i, j) > threshold; };
  auto mark = [&](int i, int j) -> char& { return seen[static_cast<size_t>(j - 1) * nx + (i - 1)]; };
  if (r.cells == 0) r.j_low = r.j_high = j0;
  std::vector<std::pair<int, int>> stack = {{i0, j0}};
  mark(i0, j0) = 1;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    ++r.cells;
    r.sum_x += (i - 0.5) * gas.dx();
    r.sum_y += (j - 0.5) * gas.dy();
    r.j_low = std::min(r.j_low, j);
    r.j_high = std::max(r.j_high, j);
    const int ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
    for (int k = 0; k < 4; ++k) {
      if (ni[k] < 1 || ni[k] > nx || nj[k] < 1 || nj[k] > ny) continue;
      char& m = mark(ni[k], nj[k]);
      if (m || !inside(ni[k], nj[k])) continue;
      m = 1;
      stack.push_back({ni[k], nj[k]});
    }
  }
}

double equivalent_diameter(long cells, const GasSolver& gas) {
  const double area = static_cast<double>(cells) * gas.dx() * gas.dy();
  return std::sqrt(4.0 * area / M_PI);
}

BubbleRegion finish(const RegionSums& r, const GasSolver& gas) {
  BubbleRegion b;
  if (r.cells == 0) return b;
  b.cells = r.cells;
  b.equivalent_diameter = equivalent_diameter(r.cells, gas);
  b.x = r.sum_x / r.cells;
  b.y = r.sum_y / r.cells;
  b.bottom = (r.j_low - 1) * gas.dy();
  b.top = r.j_high * gas.dy();
  return b;
}

}  // namespace

double bubble_equivalent_diameter(const GasSolver& gas, double x, double y, double threshold) {
  const int nx = gas.nx(), ny = gas.ny();
  // interior cell (i, j), i = 1..nx, j = 1..ny, spans [(i-1) dx, i dx) x [(j-1) dy, j dy)
  const int i0 = std::clamp(static_cast<int>(std::floor(x / gas.dx())) + 1, 1, nx);
  const int j0 = std::clamp(static_cast<int>(std::floor(y / gas.dy())) + 1, 1, ny);
  if (!(gas.void_fraction_at(i0, j0) > threshold)) return 0.0;
  std::vector<char> seen(static_cast<size_t>(nx) * ny, 0);
  RegionSums r;
  fill(gas, i0, j0, threshold, seen, r);
  return equivalent_diameter(r.cells, gas);
}

BedBubbles find_bubbles(const GasSolver& gas, double threshold) {
  const int nx = gas.nx(), ny = gas.ny();
  std::vector<char> seen(static_cast<size_t>(nx) * ny, 0);
  auto fresh = [&](int i, int j) {
    return !seen[static_cast<size_t>(j - 1) * nx + (i - 1)] && gas.void_fraction_at(i, j) > threshold;
  };
  BedBubbles out;
  // the freeboard first, from every cell of the top row: what is left over
  // afterwards cannot reach the top
  RegionSums top;
  for (int i = 1; i <= nx; ++i)
    if (fresh(i, ny)) fill(gas, i, ny, threshold, seen, top);
  out.freeboard = finish(top, gas);
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) {
      if (!fresh(i, j)) continue;
      RegionSums r;
      fill(gas, i, j, threshold, seen, r);
      out.bubbles.push_back(finish(r, gas));
    }
  std::stable_sort(out.bubbles.begin(), out.bubbles.end(),
                   [](const BubbleRegion& a, const BubbleRegion& b) { return a.cells > b.cells; });
  return out;
}

BubbleRegion largest_bubble(const GasSolver& gas, double threshold) {
  const BedBubbles b = find_bubbles(gas, threshold);
  return b.bubbles.empty() ? BubbleRegion{} : b.bubbles.front();
}

double probe_value(const GasSolver& gas, const ProbeSpec& probe) {
  if (probe.kind == ProbeKind::Bubble)
    return probe.at == BubbleTarget::Largest ? largest_bubble(gas, probe.threshold).equivalent_diameter
                                             : bubble_equivalent_diameter(gas, probe.x, probe.y, probe.threshold);
  return gas.pressure_at(probe.x, probe.y);
}

}  // namespace dpm
